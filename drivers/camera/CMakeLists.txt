# Colour cameras (V4L2 via OpenCV) and replay of recorded colour / depth streams.
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
att_library(att_camera SOURCES v4l2_colour.cpp replay_camera.cpp pcd_frame.cpp factory.cpp
  DEPS att_hal att_config opencv_core opencv_imgcodecs opencv_videoio)
# PCL only in pcd_frame.cpp
target_include_directories(att_camera PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(att_camera PRIVATE ${PCL_LIBRARIES})
att_test(camera_test SOURCES camera_test.cpp DEPS att_camera opencv_imgproc)
