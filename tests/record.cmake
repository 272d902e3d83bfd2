# Recording tools on recordings (issue 19, docs/recording.md): attention-eval track-bag on an
# MCAP file the daemon's recorder wrote (tests/daemon/track_bag_mcap_check.cmake).
find_program(ATT_AWK NAMES awk mawk gawk)
if(TARGET daemon_lockstep_events AND TARGET attention-eval AND ATT_AWK AND ATT_BUILD_TESTS)
  add_test(NAME track_bag_reads_mcap
    COMMAND ${CMAKE_COMMAND} -DREC=$<TARGET_FILE:daemon_lockstep_events> -DEVAL=$<TARGET_FILE:attention-eval>
            -DAWK=${ATT_AWK} -DROOT=${ATT_SOURCE_ROOT} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/track-bag-mcap
            -P ${CMAKE_CURRENT_LIST_DIR}/daemon/track_bag_mcap_check.cmake)
  set_tests_properties(track_bag_reads_mcap PROPERTIES LABELS "record;sim;heavy" TIMEOUT 300)
endif()
