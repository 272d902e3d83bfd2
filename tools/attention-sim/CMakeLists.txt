# attention-sim: renders a scenario to files for inspection (issue 3).
add_executable(attention-sim main.cpp)
target_link_libraries(attention-sim PRIVATE att_sim att_tools_common opencv_core opencv_imgproc opencv_imgcodecs)
att_warnings(attention-sim)
install(TARGETS attention-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(ATT_BUILD_TESTS)
  # Smoke test: the documented command runs and writes its files; bad input fails cleanly.
  add_test(NAME sim_attention_sim_smoke
           COMMAND attention-sim ${ATT_SOURCE_ROOT}/config/scenarios/demo.yaml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/smoke --seconds 1 --image-rate 2)
  add_test(NAME sim_attention_sim_bad_scenario
           COMMAND attention-sim ${CMAKE_CURRENT_SOURCE_DIR}/missing.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad)
  set_tests_properties(sim_attention_sim_bad_scenario PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(sim_attention_sim_smoke sim_attention_sim_bad_scenario PROPERTIES LABELS sim TIMEOUT 120)
endif()
