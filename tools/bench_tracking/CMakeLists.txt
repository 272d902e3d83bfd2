# Benchmarks of the person-awareness hot paths (issue 4, tracking engineer):
# detection + tracking per scan pair, tracker with many tracks, visual verification.
att_benchmark(bench_tracking SOURCES bench_tracking.cpp
  DEPS att_core_tracking att_core_verify att_core_people att_hal opencv_imgcodecs opencv_imgproc)
if(TARGET bench_tracking)
  target_compile_definitions(bench_tracking PRIVATE ATT_BENCH_LEG_MODEL="${ATT_SOURCE_ROOT}/config/models/legs.yaml")
endif()
