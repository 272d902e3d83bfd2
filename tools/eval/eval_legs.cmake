# attention-eval legs (issue 4): leg detector precision/recall/AP on held-out real scans.
target_sources(attention-eval PRIVATE ${CMAKE_CURRENT_LIST_DIR}/legs.cpp)
target_link_libraries(attention-eval PRIVATE att_core_people att_replay att_config_people att_sim)
set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/legs.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  ATT_LEGS_DATA_DIR="${ATT_DATA_DIR}/laser" ATT_LEGS_MODEL="${ATT_SOURCE_ROOT}/config/models/legs.yaml"
  ATT_LEGS_SCENARIOS="${ATT_SOURCE_ROOT}/config/scenarios")
