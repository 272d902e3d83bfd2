# attention-train legs (issue 4): the leg classifier from the leg_tracker bags.
target_sources(attention-train PRIVATE ${CMAKE_CURRENT_LIST_DIR}/legs.cpp ${CMAKE_CURRENT_LIST_DIR}/leg_cv.cpp
  ${CMAKE_CURRENT_LIST_DIR}/annotate_legs.cpp)
target_link_libraries(attention-train PRIVATE att_core_people att_replay att_config_people)
set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/legs.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  ATT_LEGS_DATA_DIR="${ATT_DATA_DIR}/laser" ATT_LEGS_MODEL="${ATT_SOURCE_ROOT}/config/models/legs.yaml")
if(ATT_BUILD_TESTS)
  # --cv on two bags with small forests: one fold per bag, pooled figures; bad input fails.
  add_test(NAME train_legs_cv_smoke
           COMMAND attention-train legs --cv --train-bags 1,2 --trees 5)
  set_tests_properties(train_legs_cv_smoke PROPERTIES PASS_REGULAR_EXPRESSION
    "\"folds\": \\[{\"bag\": \"positive_1\".*{\"bag\": \"positive_2\".*\"pooled\": {\"ap\": 0\\.[0-9]+.*\"best_recall_at_precision_0\\.9\"")
  add_test(NAME train_legs_cv_one_bag COMMAND attention-train legs --cv --train-bags 1 --trees 5)
  add_test(NAME train_legs_drop_without_cv COMMAND attention-train legs --drop-features 3 --out ${CMAKE_CURRENT_BINARY_DIR}/unused.yaml)
  set_tests_properties(train_legs_cv_one_bag train_legs_drop_without_cv PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(train_legs_cv_smoke train_legs_cv_one_bag train_legs_drop_without_cv PROPERTIES
    LABELS "people;eval;heavy" TIMEOUT 300)
endif()
