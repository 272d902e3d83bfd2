# core/gaze: active gaze for person verification (paper III-C).
att_library(att_core_gaze SOURCES gaze_scheduler.cpp DEPS att_hal Eigen3::Eigen)
att_test(gaze_scheduler_test SOURCES gaze_scheduler_test.cpp DEPS att_core_gaze LABELS tracking)
