# Vendored from people_msgs (github.com/wg-perception/people, ROS 2 release), BSD licence: drivers/dds/msg/README.md
std_msgs/Header header
people_msgs/Person[] people
