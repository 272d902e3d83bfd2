# Vendored from rmw_dds_common (github.com/ros2/rmw_dds_common, Humble), Apache-2.0 licence: drivers/dds/msg/README.md
Gid gid
NodeEntitiesInfo[] node_entities_info_seq
