# core/people: laser leg and torso detection (issue 4). Tracking lives in core/tracking.
att_library(att_core_people
  SOURCES scan_segments.cpp leg_detector.cpp leg_detector_augment.cpp torso_detector.cpp leg_evaluation.cpp leg_autolabel.cpp
  DEPS att_hal Eigen3::Eigen opencv_core opencv_ml)
att_test(core_people_segments_test SOURCES scan_segments_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_torso_test SOURCES torso_detector_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_leg_test SOURCES leg_detector_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_leg_augment_test SOURCES leg_detector_augment_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_evaluation_test SOURCES leg_evaluation_test.cpp DEPS att_core_people LABELS people)
att_test(core_people_autolabel_test SOURCES leg_autolabel_test.cpp DEPS att_core_people LABELS people)
# The shipped model on real held-out data; floors from docs/eval/legs.md minus a margin.
att_test(core_people_leg_data_test SOURCES leg_detector_data_test.cpp DEPS att_core_people att_replay LABELS people)
target_compile_definitions(core_people_leg_data_test PRIVATE
  ATT_LEGS_MIN_RECALL=0.55 ATT_LEGS_MIN_PRECISION=0.80 ATT_LEGS_MIN_AP=0.85 ATT_LEGS_MAX_FALSE_PER_SCAN=0.4 ATT_LEGS_TWO_LEG_CLASS=0)
