# tools/bench_pointing (issue 5): the simulated pointing experiment shared by
# attention-eval and attention-train, and the Google Benchmark suite of the pipeline.
att_library(att_pointing_experiment SOURCES experiment.cpp population.cpp DEPS att_core_pointing att_core_gaze att_sim att_hal)
if(ATT_BUILD_TESTS)
  att_test(pointing_sim_test SOURCES sim_test.cpp DEPS att_pointing_experiment LABELS pointing TIMEOUT 120)
endif()
if(ATT_BUILD_BENCHMARKS)
  find_package(PCL QUIET COMPONENTS common search segmentation)
  att_benchmark(bench_pointing SOURCES bench_pointing.cpp DEPS att_core_pointing att_pointing_experiment)
  if(PCL_FOUND)
    # PCL stays in this one translation unit (slow headers).
    target_compile_definitions(bench_pointing PRIVATE ATT_HAVE_PCL=1)
    target_include_directories(bench_pointing SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(bench_pointing PRIVATE ${PCL_LIBRARIES})
  endif()
endif()
