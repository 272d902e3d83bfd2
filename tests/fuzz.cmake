# Fuzz harnesses (issue 18): one per parser of outside bytes, tests/fuzz/fuzz_<name>.cpp,
# each defining LLVMFuzzerTestOneInput.
#  * ATT_FUZZ=ON (the `fuzz` preset: clang, libFuzzer, ASan+UBSan): libFuzzer binaries,
#    run for a bounded time by tools/fuzz.sh (a CI stage) or for hours (a campaign).
#  * Otherwise (gcc; the ci and asan presets): each harness is linked with
#    tests/fuzz/replay_main.cpp and ctest runs it once over its seed corpus and its
#    regression inputs (tests/fuzz/regressions/<name>/: every input that ever crashed it).
set(_fuzz_dir ${CMAKE_CURRENT_LIST_DIR}/fuzz)
set(ATT_FUZZ_HARNESSES "" CACHE INTERNAL "names of the fuzz harnesses")

# att_fuzz(name DEPS lib... [SOURCES extra.cpp...] [SEEDS dir-or-file...])
function(att_fuzz name)
  cmake_parse_arguments(A "" "" "DEPS;SOURCES;SEEDS" ${ARGN})
  set(target fuzz_${name})
  set(seeds ${A_SEEDS})
  if(EXISTS ${_fuzz_dir}/corpus/${name})
    list(PREPEND seeds ${_fuzz_dir}/corpus/${name})
  endif()
  if(EXISTS ${_fuzz_dir}/regressions/${name})
    list(APPEND seeds ${_fuzz_dir}/regressions/${name})
  endif()
  if(ATT_FUZZ)
    add_executable(${target} ${_fuzz_dir}/fuzz_${name}.cpp ${A_SOURCES})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${_fuzz_dir}/fuzz_${name}.cpp ${A_SOURCES} ${_fuzz_dir}/replay_main.cpp)
    add_test(NAME ${target}_corpus COMMAND ${target} ${seeds})
    set_tests_properties(${target}_corpus PROPERTIES LABELS "fuzz" TIMEOUT 300)
  endif()
  target_link_libraries(${target} PRIVATE ${A_DEPS} Threads::Threads)
  att_warnings(${target})
  # the seed folders, for tools/fuzz.sh (one line per harness: name dir...)
  string(REPLACE ";" " " seed_words "${seeds}")
  set_property(GLOBAL APPEND_STRING PROPERTY ATT_FUZZ_LIST "${name} ${seed_words}\n")
endfunction()

if(ATT_FUZZ)
  # the canopen harness's rig (three simulated drives, the in-process bus): no coverage
  # feedback from it (tests/fuzz/rig_ignorelist.txt), still under ASan + UBSan, at -O2
  # (the preset's -O1 leaves its std::map object dictionary uninlined: 7 % of the time)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/drivers/canopen/cia402_sim_drive.cpp
                              ${PROJECT_SOURCE_DIR}/drivers/canopen/inproc_bus.cpp
                              DIRECTORY ${PROJECT_SOURCE_DIR}/drivers/canopen
                              PROPERTIES COMPILE_OPTIONS "-fsanitize-coverage-ignorelist=${_fuzz_dir}/rig_ignorelist.txt;-O2")
endif()

att_fuzz(scip DEPS att_hokuyo)
att_fuzz(canopen DEPS att_canopen)
att_fuzz(request DEPS att_daemon_core)
att_fuzz(rosbag DEPS att_replay SEEDS ${ATT_DATA_DIR}/laser/positive_2_extracted.bag)
att_fuzz(ros2msg DEPS att_ros2msg)
att_fuzz(mcap DEPS att_mcap)
att_fuzz(config DEPS att_daemon_core att_config att_config_people att_config_tracking att_config_gaze
         att_config_pointing att_config_showing att_config_verify att_core_people att_core_tracking att_core_gaze
         att_core_pointing att_core_showing att_core_verify SOURCES ${PROJECT_SOURCE_DIR}/daemon/settings.cpp
         ${PROJECT_SOURCE_DIR}/daemon/sinks/foxglove_config.cpp ${PROJECT_SOURCE_DIR}/daemon/sinks/record_params.cpp
         ${PROJECT_SOURCE_DIR}/daemon/sinks/ros2_params.cpp
         SEEDS ${PROJECT_SOURCE_DIR}/config/attentiond.yaml ${PROJECT_SOURCE_DIR}/config/attentiond-fake.yaml)
if(TARGET att_sim)
  att_fuzz(scenario DEPS att_sim SEEDS ${PROJECT_SOURCE_DIR}/config/scenarios)
endif()

get_property(_fuzz_list GLOBAL PROPERTY ATT_FUZZ_LIST)
file(WRITE ${PROJECT_BINARY_DIR}/fuzz_harnesses.txt "${_fuzz_list}")

if(NOT ATT_FUZZ)
  att_executable(fuzz_make_seeds "${_fuzz_dir}/make_seeds.cpp" "att_hokuyo;att_canopen;att_replay")
endif()
