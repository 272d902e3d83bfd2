# drivers/replay: ROS 1 bag v2.0 reader and replay LaserScanner/OdometrySource (issue 4);
# hal samples from MCAP files (mcap_source.hpp, issue 19).
# bz2/lz4 chunk decompression when the libraries are installed (libbz2-dev, liblz4-dev).
find_package(BZip2 QUIET)
find_path(ATT_LZ4_INCLUDE_DIR lz4frame.h)
find_library(ATT_LZ4_LIBRARY lz4)

att_library(att_replay
  SOURCES rosbag.cpp replay_driver.cpp annotated_scans.cpp mcap_source.cpp mcap_driver.cpp
  DEPS att_hal att_config att_mcap att_ros2msg_convert Eigen3::Eigen Threads::Threads)
if(BZIP2_FOUND)
  target_compile_definitions(att_replay PRIVATE ATT_HAVE_BZ2=1)
  target_include_directories(att_replay PRIVATE ${BZIP2_INCLUDE_DIRS})
  target_link_libraries(att_replay PRIVATE ${BZIP2_LIBRARIES})
endif()
if(ATT_LZ4_INCLUDE_DIR AND ATT_LZ4_LIBRARY)
  target_compile_definitions(att_replay PRIVATE ATT_HAVE_LZ4=1)
  target_include_directories(att_replay PRIVATE ${ATT_LZ4_INCLUDE_DIR})
  target_link_libraries(att_replay PRIVATE ${ATT_LZ4_LIBRARY})
endif()

att_test(replay_rosbag_test SOURCES rosbag_test.cpp DEPS att_replay LABELS replay people)
att_test(replay_driver_test SOURCES replay_driver_test.cpp DEPS att_replay LABELS replay people)
