# Vendored from hri_msgs (github.com/ros4hri/hri_msgs, REP 155), Apache-2.0 licence: drivers/dds/msg/README.md
# This message encodes a list of ROS4HRI IDs (eg face ids, body ids, person
# ids...).
# It is for instance published on /humans/faces/tracked to access the list of
# currently detected faces.
std_msgs/Header header
string[] ids
