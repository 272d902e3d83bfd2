# drivers/ros2msg: ROS 2 message structs, plain CDR (XCDR1) codec and ros2msg schema texts
# (issues 17 and 19: shared by the DDS layer, the Foxglove live view and MCAP recording).
att_library(att_ros2msg SOURCES cdr.cpp messages.cpp)
att_test(ros2msg_test SOURCES messages_test.cpp DEPS att_ros2msg LABELS ros2msg)
