# Vendored from people_msgs (github.com/wg-perception/people, ROS 2 release), BSD licence: drivers/dds/msg/README.md
string              name
geometry_msgs/Point position
geometry_msgs/Point velocity
float64             reliability
string[]            tagnames
string[]            tags
