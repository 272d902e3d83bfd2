# att_config_gaze: YAML binding of the gaze scheduler (core/gaze, issue 4).
att_library(att_config_gaze SOURCES ${CMAKE_CURRENT_LIST_DIR}/gaze.cpp DEPS att_config att_core_gaze)
