# attention-soak: the long run of the whole daemon (docs/soak.md; its short ctest run is
# in tests/soak.cmake).
if(TARGET attentiond)
  add_executable(attention-soak main.cpp ${ATT_SOURCE_ROOT}/tools/attentionctl/client.cpp)
  target_link_libraries(attention-soak PRIVATE nlohmann_json::nlohmann_json)
  target_include_directories(attention-soak PRIVATE ${ATT_SOURCE_ROOT})
  target_compile_definitions(attention-soak PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>"
                                                   ATT_SOURCE_DIR="${ATT_SOURCE_ROOT}")
  add_dependencies(attention-soak attentiond)
  att_warnings(attention-soak)
endif()
