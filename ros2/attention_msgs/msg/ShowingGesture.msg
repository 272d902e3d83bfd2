# An object shown to the robot, recognised by attentiond (docs/ros2.md).
# header.stamp: the sample time; header.frame_id: the frame of position ("odom" by default).
std_msgs/Header header

# The showing person ("" if not known): the body id as in /humans/bodies/tracked.
string person_id

# The recognised object's name ("unknown" for an unrecognised object) and recognition score (0..1).
string object
float64 score

# The object's bounding-box centre and size (m).
geometry_msgs/Point position
geometry_msgs/Vector3 size
