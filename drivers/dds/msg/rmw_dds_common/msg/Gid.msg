# Vendored from rmw_dds_common (github.com/ros2/rmw_dds_common, Iron and later), Apache-2.0 licence: drivers/dds/msg/README.md
char[16] data
