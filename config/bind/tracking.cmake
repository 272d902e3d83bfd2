# att_config_tracking: YAML binding of the person tracker (core/tracking, issue 4).
# (verify.cmake and gaze.cmake bind the verifier and the gaze scheduler; the test below
# covers all three.)
att_library(att_config_tracking SOURCES ${CMAKE_CURRENT_LIST_DIR}/tracking.cpp DEPS att_config att_core_tracking)
att_test(config_tracking_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/tracking_test.cpp
  DEPS att_config_tracking att_config_verify att_config_gaze LABELS tracking)
