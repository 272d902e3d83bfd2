# drivers/ros2in: ROS 2 topics as HAL backends (the `ros2` driver; issue 17 item 3,
# docs/ros2.md): LaserScan, Odometry, Image / CompressedImage, PointCloud2 / depth Images
# read with Cyclone DDS (drivers/dds), converted by drivers/ros2msg/convert.
if(NOT TARGET att_dds)
  return()
endif()
att_library(att_ros2in SOURCES ros2in.cpp DEPS att_dds att_ros2msg_convert att_hal att_config Threads::Threads)
# Starts DDS: in a network namespace with only lo, on the loopback-only profile.
if(ATT_BUILD_TESTS)
  att_executable(ros2in_test ros2in_test.cpp "att_ros2in;GTest::gtest;GTest::gtest_main")
  add_test(NAME ros2in_test COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/netns.sh $<TARGET_FILE:ros2in_test>)
  set_tests_properties(ros2in_test PROPERTIES TIMEOUT 120 LABELS dds)
endif()
