# Checks against the official JavaScript libraries (issues 17 and 19): our CDR bytes against
# @foxglove/rosmsg2-serialization, our MCAP files read by @mcap/core, and theirs read by ours.
# tests/npm/package-lock.json pins them; tools/setup.d/npm.sh installs them (npm ci), so the
# tests need no network. Label npm.
att_executable(npm_fixtures "${CMAKE_CURRENT_LIST_DIR}/npm/fixtures.cpp" "att_mcap;att_ros2msg;nlohmann_json::nlohmann_json")
if(TARGET npm_fixtures AND ATT_BUILD_TESTS)
  set(_npm_dir ${CMAKE_CURRENT_LIST_DIR}/npm)
  set(_npm_work ${CMAKE_CURRENT_BINARY_DIR}/npm-fixtures)
  add_test(NAME npm_ros2msg_schemas COMMAND ${_npm_dir}/run.sh schemas)
  add_test(NAME npm_dds_idl COMMAND ${_npm_dir}/run.sh dds)
  add_test(NAME npm_fixtures_write COMMAND ${_npm_dir}/run.sh write $<TARGET_FILE:npm_fixtures> ${_npm_work})
  add_test(NAME npm_official_libraries_judge_ours COMMAND ${_npm_dir}/run.sh judge $<TARGET_FILE:npm_fixtures> ${_npm_work})
  add_test(NAME npm_we_read_theirs COMMAND ${_npm_dir}/run.sh check $<TARGET_FILE:npm_fixtures> ${_npm_work})
  set_tests_properties(npm_fixtures_write PROPERTIES FIXTURES_SETUP npm_ours)
  set_tests_properties(npm_official_libraries_judge_ours PROPERTIES FIXTURES_REQUIRED npm_ours FIXTURES_SETUP npm_theirs)
  set_tests_properties(npm_we_read_theirs PROPERTIES FIXTURES_REQUIRED "npm_ours;npm_theirs")
  set_tests_properties(npm_ros2msg_schemas npm_dds_idl npm_fixtures_write npm_official_libraries_judge_ours npm_we_read_theirs
                       PROPERTIES LABELS npm TIMEOUT 300 RESOURCE_LOCK npm_fixtures)
endif()

# The bytes of the DDS layer (Cyclone, the idlc types of drivers/dds) for every type it
# writes or reads, against @foxglove/rosmsg2-serialization from the real .msg files, both
# ways (tests/npm/dds_fixtures.cpp, dds_check.js). Starts DDS: in a network namespace with
# only lo (tests/dds/netns.sh), on the loopback-only profile.
if(TARGET att_dds AND ATT_BUILD_TESTS)
  att_executable(npm_dds_fixtures "${CMAKE_CURRENT_LIST_DIR}/npm/dds_fixtures.cpp" "att_dds;nlohmann_json::nlohmann_json")
endif()
if(TARGET npm_dds_fixtures)
  set(_npm_dir ${CMAKE_CURRENT_LIST_DIR}/npm)
  set(_dds_work ${CMAKE_CURRENT_BINARY_DIR}/npm-dds)
  add_test(NAME npm_dds_bytes_write COMMAND ${_npm_dir}/run.sh ddswrite $<TARGET_FILE:npm_dds_fixtures> ${_dds_work})
  add_test(NAME npm_dds_bytes_judged COMMAND ${_npm_dir}/run.sh ddsjudge ${_dds_work})
  add_test(NAME npm_dds_bytes_we_read_theirs COMMAND ${_npm_dir}/run.sh ddsread $<TARGET_FILE:npm_dds_fixtures> ${_dds_work})
  set_tests_properties(npm_dds_bytes_write PROPERTIES FIXTURES_SETUP npm_dds_ours)
  set_tests_properties(npm_dds_bytes_judged PROPERTIES FIXTURES_REQUIRED npm_dds_ours FIXTURES_SETUP npm_dds_theirs)
  set_tests_properties(npm_dds_bytes_we_read_theirs PROPERTIES FIXTURES_REQUIRED "npm_dds_ours;npm_dds_theirs")
  set_tests_properties(npm_dds_bytes_write npm_dds_bytes_judged npm_dds_bytes_we_read_theirs
                       PROPERTIES LABELS "npm;dds" TIMEOUT 120 RESOURCE_LOCK npm_dds_fixtures)
endif()

# The Foxglove live view against Foxglove's own client (@foxglove/ws-protocol + ws): tests/npm/liveview.js.
if(TARGET attentiond AND ATT_BUILD_TESTS)
  add_test(NAME npm_liveview COMMAND ${CMAKE_CURRENT_LIST_DIR}/npm/run.sh liveview $<TARGET_FILE:attentiond>
                                     ${CMAKE_CURRENT_BINARY_DIR}/npm-liveview)
  set_tests_properties(npm_liveview PROPERTIES LABELS "npm;daemon;heavy" TIMEOUT 300)
  # issue 19: our recordings read by @mcap/core, a rosbag2-style file of theirs replayed by
  # attentiond --replay, corrupt and truncated files (tests/npm/record_check.js)
  add_test(NAME npm_recording_and_replay
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/npm/run.sh record $<TARGET_FILE:attentiond> ${CMAKE_CURRENT_BINARY_DIR}/npm-record)
  set_tests_properties(npm_recording_and_replay PROPERTIES LABELS "npm;record;heavy" TIMEOUT 300)
endif()
