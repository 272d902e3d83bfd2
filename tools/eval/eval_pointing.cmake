# attention-eval pointing | gestures (issue 5): the paper's VI-A / VI-B experiments.
target_sources(attention-eval PRIVATE ${CMAKE_CURRENT_LIST_DIR}/pointing.cpp)
target_link_libraries(attention-eval PRIVATE att_pointing_experiment att_core_pointing)
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/pointing.cpp PROPERTIES
  COMPILE_DEFINITIONS "ATT_POINTING_DEFAULT_MODEL=\"${ATT_SOURCE_ROOT}/config/models/pointing_hmm.yaml\"")
