# core/people: laser leg and torso detection (issue 4). Tracking lives in core/tracking.
att_library(att_core_people
  SOURCES scan_segments.cpp leg_detector.cpp torso_detector.cpp leg_evaluation.cpp
  DEPS att_hal Eigen3::Eigen opencv_core opencv_ml)
att_test(core_people_segments_test SOURCES scan_segments_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_torso_test SOURCES torso_detector_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_leg_test SOURCES leg_detector_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_evaluation_test SOURCES leg_evaluation_test.cpp DEPS att_core_people LABELS people)
