# attention-eval showing (issue 6): the paper's VI-C experiment and harder runs in the lockstep simulator.
target_sources(attention-eval PRIVATE ${CMAKE_CURRENT_LIST_DIR}/showing.cpp)
target_link_libraries(attention-eval PRIVATE att_core_showing att_sim yaml-cpp nlohmann_json::nlohmann_json)
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/showing.cpp PROPERTIES
  COMPILE_DEFINITIONS "ATT_SOURCE_ROOT_DIR=\"${ATT_SOURCE_ROOT}\"")
