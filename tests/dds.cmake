# ROS 2 over DDS (issue 17, docs/ros2.md): the daemon seen by an independent peer on Fast
# DDS. In a network namespace with only lo (tests/dds/netns.sh), on the loopback-only
# profiles of config/dds: nothing leaves the machine. Label dds (+ heavy: ~20 s of the demo).
if(TARGET att_fastdds_peer AND TARGET att_daemon AND TARGET att_dds AND ATT_BUILD_TESTS)
  att_executable(ros2_peer_test "${CMAKE_CURRENT_LIST_DIR}/dds/ros2_peer_test.cpp;${ATT_SOURCE_ROOT}/tools/attentionctl/client.cpp"
                 "att_daemon;att_sim;att_fastdds_peer;GTest::gtest;GTest::gtest_main")
  add_test(NAME ros2_peer_test COMMAND ${CMAKE_CURRENT_LIST_DIR}/dds/netns.sh $<TARGET_FILE:ros2_peer_test>)
  set_tests_properties(ros2_peer_test PROPERTIES TIMEOUT 180 LABELS "dds;heavy")
endif()
# ROS 2 topics as the daemon's sensors (drivers/ros2in): the peer plays the demo's scans and
# odometry into DDS; the daemon on the ros2 drivers must track what it tracks on the sim ones.
if(TARGET att_fastdds_peer AND TARGET att_daemon AND TARGET att_ros2in AND ATT_BUILD_TESTS)
  att_executable(ros2_backends_test "${CMAKE_CURRENT_LIST_DIR}/dds/ros2_backends_test.cpp;${ATT_SOURCE_ROOT}/tools/attentionctl/client.cpp"
                 "att_daemon;att_sim;att_fastdds_peer;GTest::gtest;GTest::gtest_main")
  add_test(NAME ros2_backends_test COMMAND ${CMAKE_CURRENT_LIST_DIR}/dds/netns.sh $<TARGET_FILE:ros2_backends_test>)
  set_tests_properties(ros2_backends_test PROPERTIES TIMEOUT 240 LABELS "dds;heavy")
endif()
# A sample with an empty payload: where Cyclone drops it and why nothing can count it.
if(TARGET att_fastdds_peer AND TARGET att_dds AND ATT_BUILD_TESTS)
  att_executable(dds_empty_payload_test "${CMAKE_CURRENT_LIST_DIR}/dds/empty_payload_test.cpp"
                 "att_dds;att_fastdds_peer;GTest::gtest;GTest::gtest_main")
  add_test(NAME dds_empty_payload_test COMMAND ${CMAKE_CURRENT_LIST_DIR}/dds/netns.sh $<TARGET_FILE:dds_empty_payload_test>)
  # Under ASan (the only Fast DDS peer test outside `heavy`): Debian's libfastrtps 2.9 frees
  # its StatisticsWriterImpl (88 bytes) through a base of 56 at DataWriter deletion, which
  # ASan's new-delete-type-mismatch check aborts on. That one check is off for this test (a
  # defect in the library, not in our code); leaks and everything else stay checked.
  set_tests_properties(dds_empty_payload_test PROPERTIES TIMEOUT 60 LABELS dds
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0")
endif()
