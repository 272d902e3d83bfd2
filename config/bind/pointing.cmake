# att_config_pointing: YAML binding of core/pointing's PointingParams.
att_library(att_config_pointing SOURCES ${CMAKE_CURRENT_LIST_DIR}/pointing.cpp DEPS att_config)
target_include_directories(att_config_pointing PUBLIC ${ATT_SOURCE_ROOT})
