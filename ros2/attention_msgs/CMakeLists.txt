# attention_msgs: a ROS 2 interface package. Copy this directory into a colcon workspace
# (src/attention_msgs) and `colcon build` it to echo attentiond's gesture topics with ros2
# tools. It is not part of attentiond's own build (which has no ROS): attentiond's DDS
# layer uses the IDL generated from these .msg files (drivers/dds/ros2_types.idl).
cmake_minimum_required(VERSION 3.8)
project(attention_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/PointingGesture.msg"
  "msg/ShowingGesture.msg"
  DEPENDENCIES std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
