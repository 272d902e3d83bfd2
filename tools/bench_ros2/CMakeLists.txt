# bench_ros2: the daemon's cost of ROS 2 over DDS (CPU, tracker loop time, scan stamp ->
# /people at a Fast DDS peer), without / with --ros2 (Google Benchmark, not a ctest; run
# it through tests/dds/netns.sh: it starts DDS).
if(TARGET att_fastdds_peer AND TARGET attentiond AND TARGET att_sim)
  att_benchmark(bench_ros2 SOURCES ros2_bench.cpp ${ATT_SOURCE_ROOT}/tools/attentionctl/client.cpp
                DEPS att_fastdds_peer att_sim att_tools_common nlohmann_json::nlohmann_json)
  if(TARGET bench_ros2)
    target_compile_definitions(bench_ros2 PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>")
  endif()
endif()
