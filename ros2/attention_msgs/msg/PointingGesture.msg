# A pointing gesture recognised by attentiond (docs/ros2.md).
# header.stamp: the sample time of the gesture; header.frame_id: the frame of every point
# and direction below (the odometry frame, "odom" by default).
std_msgs/Header header

# The pointing person: the body id of /humans/bodies/tracked and of the tf frame body_<id>.
string person_id

# The eye-hand ray: origin at the eye, unit direction through the hand.
geometry_msgs/Point eye_hand_origin
geometry_msgs/Vector3 eye_hand_direction

# The elbow-hand ray (forearm). All zero when the estimator did not provide it.
geometry_msgs/Point elbow_hand_origin
geometry_msgs/Vector3 elbow_hand_direction

# The matched target: its name ("" if no target matched), its position, the distance
# from the target to the ray (m) and the angle between the ray and the target direction (rad).
string target
geometry_msgs/Point target_position
float64 distance
float64 angle
