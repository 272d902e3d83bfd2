# core/pointing: pointing-gesture recognition from one ToF camera (paper Sec. V).
att_library(att_core_pointing
  SOURCES types.cpp body.cpp head.cpp hmm.cpp gesture.cpp pointing_pipeline.cpp
  DEPS att_hal Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_objdetect)
att_test(core_pointing_test
  SOURCES types_test.cpp body_test.cpp hmm_test.cpp gesture_test.cpp pointing_pipeline_test.cpp
  DEPS att_core_pointing
  LABELS pointing
  TIMEOUT 900)  # ~5 s in the ci build; over 120 s under ASan+UBSan at -O1
