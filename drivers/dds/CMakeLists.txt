# drivers/dds: the ROS 2-compatible DDS layer on Cyclone DDS (issue 17, docs/ros2.md).
# ros2_types.idl (generated from the ROS 2 .msg files by tests/npm/gen_dds.js) is
# compiled by Cyclone's idlc at build time into one C translation unit.
find_package(CycloneDDS CONFIG QUIET)
if(NOT CycloneDDS_FOUND)
  message(WARNING "Cyclone DDS not found (tools/setup.sh installs cyclonedds-dev): ROS 2 support left out")
  return()
endif()
find_program(ATT_IDLC idlc)
if(NOT ATT_IDLC)
  message(WARNING "idlc not found (tools/setup.sh installs cyclonedds-tools): ROS 2 support left out")
  return()
endif()
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
add_custom_command(
  OUTPUT ${_gen}/ros2_types.c ${_gen}/ros2_types.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${ATT_IDLC} -o ${_gen} ${CMAKE_CURRENT_SOURCE_DIR}/ros2_types.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros2_types.idl
  COMMENT "idlc ros2_types.idl")
add_library(att_dds_types STATIC ${_gen}/ros2_types.c)
target_include_directories(att_dds_types PUBLIC ${_gen})
target_link_libraries(att_dds_types PUBLIC CycloneDDS::ddsc)
set_target_properties(att_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
att_library(att_dds SOURCES dds.cpp DEPS att_dds_types)
# Tests that start DDS run in a network namespace with only `lo` (tests/dds/netns.sh) and
# on config/dds/cyclonedds-loopback.xml: nothing leaves the machine.
if(ATT_BUILD_TESTS)
  att_executable(dds_test dds_test.cpp "att_dds;att_ros2msg;GTest::gtest;GTest::gtest_main")
  add_test(NAME dds_test COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/netns.sh $<TARGET_FILE:dds_test>)
  set_tests_properties(dds_test PROPERTIES TIMEOUT 120 LABELS dds)
endif()

# The independent peer on Fast DDS (tests/dds): against the whole daemon (att_daemon).
find_package(fastrtps CONFIG QUIET)
find_package(fastcdr CONFIG QUIET)
if(ATT_BUILD_TESTS AND fastrtps_FOUND AND fastcdr_FOUND)
  set(_peer ${PROJECT_SOURCE_DIR}/tests/dds)
  add_library(att_fastdds_peer STATIC ${_peer}/fastdds_peer.cpp)
  target_include_directories(att_fastdds_peer PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(att_fastdds_peer PUBLIC fastrtps fastcdr)
elseif(ATT_BUILD_TESTS)
  message(WARNING "Fast DDS not found (tools/setup.sh installs libfastrtps-dev): the ROS 2 peer tests are left out")
endif()
