# core/tracking: multi-hypothesis person tracker (paper III-A), Hungarian method, CLEAR-MOT.
att_library(att_core_tracking
  SOURCES hungarian.cpp person_tracker.cpp clear_mot.cpp
  DEPS att_hal Eigen3::Eigen)
att_test(tracking_hungarian_test SOURCES hungarian_test.cpp DEPS att_core_tracking LABELS tracking)
att_test(tracking_clear_mot_test SOURCES clear_mot_test.cpp DEPS att_core_tracking LABELS tracking)
att_test(tracking_person_tracker_test SOURCES person_tracker_test.cpp DEPS att_core_tracking LABELS tracking)
# Track life on the real recordings (shipped leg model + tracker; issue 16).
att_test(tracking_person_tracker_data_test SOURCES person_tracker_data_test.cpp
  DEPS att_core_tracking att_core_people att_replay LABELS tracking)
