# drivers/ros2msg: ROS 2 message structs, plain CDR (XCDR1) codec and ros2msg schema texts
# (issues 17 and 19: shared by the DDS layer, the Foxglove live view and MCAP recording).
att_library(att_ros2msg SOURCES cdr.cpp messages.cpp)
att_test(ros2msg_test SOURCES messages_test.cpp DEPS att_ros2msg LABELS ros2msg)
# hal sensor types <-> these messages (both directions); JPEG by OpenCV's imgcodecs.
att_library(att_ros2msg_convert SOURCES convert.cpp DEPS att_ros2msg att_hal opencv_core opencv_imgcodecs)
att_test(ros2msg_convert_test SOURCES convert_test.cpp DEPS att_ros2msg_convert LABELS ros2msg)
