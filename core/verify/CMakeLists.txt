# core/verify: visual verification of person tracks (paper III-B): faces (Viola-Jones),
# upper bodies on the track's projected patch.
att_library(att_core_verify SOURCES verifier.cpp
  DEPS att_hal Eigen3::Eigen opencv_core opencv_imgproc opencv_objdetect)
att_test(verify_verifier_test SOURCES verifier_test.cpp
  DEPS att_core_verify opencv_imgcodecs LABELS tracking)
