att_benchmark(bench_mcap SOURCES bench_mcap.cpp DEPS att_mcap att_ros2msg)
