# The live-view tools (docs/liveview.md): a minimal WebSocket client of our own (no Beast
# here: the daemon's foxglove_sink.cpp stays the one Beast translation unit),
# liveview-snapshot (a PNG of what the live view shows, from its channels) and
# bench_liveview (CPU and stamp-to-client delay of the live view; a measuring tool).
att_library(att_liveview_client SOURCES ws_client.cpp DEPS)
add_executable(liveview-snapshot snapshot.cpp)
target_link_libraries(liveview-snapshot PRIVATE att_liveview_client att_tools_common att_ros2msg att_hal nlohmann_json::nlohmann_json
                      opencv_core opencv_imgproc opencv_imgcodecs)
att_warnings(liveview-snapshot)
if(TARGET attentiond)
  add_executable(bench_liveview bench_liveview.cpp)
  target_link_libraries(bench_liveview PRIVATE att_liveview_client att_tools_common nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_liveview PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>")
  att_warnings(bench_liveview)
endif()
