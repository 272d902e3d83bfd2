# attention-eval track-bag / tracking (issue 4, tracking engineer).
target_sources(attention-eval PRIVATE ${CMAKE_CURRENT_LIST_DIR}/tracking.cpp ${CMAKE_CURRENT_LIST_DIR}/scan_input.cpp)
target_link_libraries(attention-eval PRIVATE att_core_tracking att_core_verify att_core_gaze att_config_tracking
  att_core_people att_replay att_sim nlohmann_json::nlohmann_json)
set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/tracking.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  ATT_TRACKING_LEG_MODEL="${ATT_SOURCE_ROOT}/config/models/legs.yaml"
  ATT_TRACKING_SCENARIOS="${ATT_SOURCE_ROOT}/config/scenarios")
