# attention-faults: the fault campaign against the whole daemon (docs/faults.md; its
# ctest run is in tests/faults.cmake).
if(TARGET attentiond)
  add_executable(attention-faults main.cpp ${ATT_SOURCE_ROOT}/tools/attentionctl/client.cpp)
  target_link_libraries(attention-faults PRIVATE att_scip_emu_sources nlohmann_json::nlohmann_json)
  target_include_directories(attention-faults PRIVATE ${ATT_SOURCE_ROOT})
  target_compile_definitions(attention-faults PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>"
                                                     ATT_SOURCE_DIR="${ATT_SOURCE_ROOT}")
  add_dependencies(attention-faults attentiond)
  att_warnings(attention-faults)
endif()
