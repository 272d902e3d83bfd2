# att_config_showing: YAML binding of the showing-gesture parameters (issue 6).
att_library(att_config_showing SOURCES ${CMAKE_CURRENT_LIST_DIR}/showing.cpp DEPS att_config att_core_showing)
att_test(config_showing_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/showing_test.cpp DEPS att_config_showing LABELS showing)
