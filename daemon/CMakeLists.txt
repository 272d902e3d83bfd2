# daemon: att_daemon_core (threads, queues, the output stream, sd_notify, logging),
# att_daemon (the stages, the command server and its operations, the wiring) and the
# attentiond executable.
set(ATT_DAEMON_DEFS ATT_VERSION="${PROJECT_VERSION}" ATT_SOURCE_ROOT="${PROJECT_SOURCE_DIR}"
    ATT_BINARY_DIR="${PROJECT_BINARY_DIR}")

att_library(att_daemon_core
  SOURCES threads.cpp sdnotify.cpp log.cpp events.cpp paths.cpp output.cpp server.cpp
  DEPS att_hal att_config_daemon spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(att_daemon_core SYSTEM PUBLIC ${Boost_INCLUDE_DIRS})
target_compile_definitions(att_daemon_core PUBLIC ${ATT_DAEMON_DEFS})

set(_att_daemon_deps att_daemon_core att_drivers_registry att_config att_core_people att_core_tracking
    att_core_gaze att_config_people att_config_tracking att_config_gaze
    att_core_pointing att_config_pointing att_core_showing att_config_showing att_core_verify att_config_verify)
att_library(att_daemon
  SOURCES settings.cpp live_settings.cpp operations.cpp daemon.cpp
          stages/tracker.cpp stages/gaze.cpp stages/gesture.cpp stages/vision.cpp stages/watchdog.cpp stages/setup.cpp
          sinks/sinks.cpp sinks/ros2_params.cpp sinks/scene.cpp sinks/foxglove_config.cpp sinks/foxglove_protocol.cpp sinks/foxglove_client.cpp
          sinks/foxglove_feed.cpp sinks/foxglove_sink.cpp sinks/record.cpp sinks/record_params.cpp sinks/record_sink.cpp sinks/replay.cpp
          sinks/diagnostics.cpp
  DEPS ${_att_daemon_deps} att_ros2msg att_ros2msg_convert att_mcap)
if(TARGET att_dds)
  target_sources(att_daemon PRIVATE sinks/ros2.cpp)
  target_link_libraries(att_daemon PUBLIC att_dds)
  target_compile_definitions(att_daemon PRIVATE ATT_HAVE_DDS=1)
endif()
if(TARGET att_sim)
  target_compile_definitions(att_daemon PRIVATE ATT_HAVE_SIM_WORLD=1)
endif()

add_executable(attentiond main.cpp)
target_link_libraries(attentiond PRIVATE att_daemon)
att_warnings(attentiond)
install(TARGETS attentiond RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

att_test(daemon_queue_test SOURCES queue_test.cpp DEPS att_daemon_core LABELS daemon tsan)
att_test(daemon_unit_test SOURCES threads_test.cpp sdnotify_test.cpp events_test.cpp DEPS att_daemon_core LABELS daemon)
att_test(daemon_server_test SOURCES server_test.cpp DEPS att_daemon_core LABELS daemon)
att_test(daemon_stages_test
  SOURCES stages/tracker_test.cpp stages/gaze_test.cpp stages/gesture_test.cpp stages/vision_test.cpp stages/driver_test.cpp
  DEPS att_daemon LABELS daemon)
att_test(daemon_output_test SOURCES output_test.cpp DEPS att_daemon_core LABELS daemon tsan)
att_test(daemon_scene_test SOURCES sinks/scene_test.cpp sinks/diagnostics_test.cpp DEPS att_daemon LABELS daemon)
att_test(daemon_foxglove_test SOURCES sinks/foxglove_protocol_test.cpp DEPS att_daemon LABELS daemon)
att_test(daemon_ros2_params_test SOURCES sinks/ros2_params_test.cpp DEPS att_daemon LABELS daemon)
