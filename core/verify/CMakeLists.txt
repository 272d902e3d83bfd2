# core/verify: visual verification of person tracks (paper III-B): faces (Viola-Jones),
# upper bodies on the track's projected patch.
att_library(att_core_verify SOURCES verifier.cpp
  DEPS att_hal Eigen3::Eigen opencv_core opencv_imgproc opencv_objdetect)
att_test(verify_verifier_test SOURCES verifier_test.cpp
  DEPS att_core_verify opencv_imgcodecs LABELS tracking)
# On simulated colour frames (att_sim is defined later, in drivers/; names resolve at generate time).
if(EXISTS ${PROJECT_SOURCE_DIR}/drivers/sim/world.cpp)
  att_test(verify_verifier_sim_test SOURCES verifier_sim_test.cpp
    DEPS att_core_verify att_sim opencv_imgcodecs LABELS tracking TIMEOUT 300)
endif()
