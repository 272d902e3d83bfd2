# attention-train legs (issue 4): the leg classifier from the leg_tracker bags.
target_sources(attention-train PRIVATE ${CMAKE_CURRENT_LIST_DIR}/legs.cpp ${CMAKE_CURRENT_LIST_DIR}/leg_cv.cpp
  ${CMAKE_CURRENT_LIST_DIR}/annotate_legs.cpp)
target_link_libraries(attention-train PRIVATE att_core_people att_replay att_config_people)
set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/legs.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  ATT_LEGS_DATA_DIR="${ATT_DATA_DIR}/laser" ATT_LEGS_MODEL="${ATT_SOURCE_ROOT}/config/models/legs.yaml")
