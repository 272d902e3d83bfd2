# core/showing: showing gestures (paper IV, issue 6): range-image clusters, hold tracker,
# object recognition (colour histograms + SIFT), the per-frame pipeline.
att_library(att_core_showing
  SOURCES segmentation.cpp hold_tracker.cpp recogniser.cpp showing_pipeline.cpp
  DEPS att_hal Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d opencv_calib3d)
att_test(showing_segmentation_test SOURCES segmentation_test.cpp DEPS att_core_showing LABELS showing)
att_test(showing_hold_test SOURCES hold_tracker_test.cpp DEPS att_core_showing LABELS showing)
att_test(showing_recogniser_test SOURCES recogniser_test.cpp DEPS att_core_showing LABELS showing)
att_test(showing_pipeline_test SOURCES showing_pipeline_test.cpp DEPS att_core_showing LABELS showing)
# End-to-end on the simulator (att_sim is defined later, in drivers/; names resolve at generate time).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/showing_sim_test.cpp AND EXISTS ${PROJECT_SOURCE_DIR}/drivers/sim/world.cpp)
  att_test(showing_sim_test SOURCES showing_sim_test.cpp DEPS att_core_showing att_sim LABELS showing TIMEOUT 120)
endif()
