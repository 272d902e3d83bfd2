# att_config_people: YAML binding of the laser leg/torso detector parameters (issue 4).
att_library(att_config_people SOURCES ${CMAKE_CURRENT_LIST_DIR}/people.cpp DEPS att_config att_core_people)
att_test(config_people_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/people_test.cpp DEPS att_config_people LABELS people)
