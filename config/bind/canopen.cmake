# config/bind/canopen.cmake: YAML binding of the CANopen joint bus parameters.
att_library(att_config_canopen SOURCES ${CMAKE_CURRENT_LIST_DIR}/canopen.cpp DEPS att_config att_hal)
att_test(config_canopen_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/canopen_test.cpp DEPS att_config_canopen)
