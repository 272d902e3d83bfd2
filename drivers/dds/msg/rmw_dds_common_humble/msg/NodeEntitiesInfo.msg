# Vendored from rmw_dds_common (github.com/ros2/rmw_dds_common, Humble), Apache-2.0 licence: drivers/dds/msg/README.md
string<=256 node_namespace
string<=256 node_name
Gid[] reader_gid_seq
Gid[] writer_gid_seq
