#pragma once
// hal sensor types <-> ROS 2 messages (drivers/ros2msg/messages.hpp), both directions.
// Shared by MCAP recording and replay, the Foxglove live view and the ROS 2 layer.
//
//   ros2msg::LaserScan m;  ros2msg::to_ros(hal_scan, m, "laser_low");
//   hal::LaserScan s;      ros2msg::to_hal(m, s);              // throws ConvertError
//
// Time: a hal::Time is a monotonic time point; it maps to a ROS stamp as the same count
// of nanoseconds since the hal clock's epoch (as drivers/replay does for ROS 1 bags), so
// stamps keep their differences and their order across topics. A negative time clamps
// to 0 (ROS stamps are unsigned in nanosec and non-negative by convention).
// Frame names are parameters: an empty frame_id argument keeps the sample's own
// header.frame_id. header.seq has no ROS 2 field: to_hal() leaves it as it was in `out`.
//
// What is lost on the way through ROS 2 (and how to_hal restores it):
//   * LaserScan: nothing (angle_max and scan_time are derived: scan_time = n * time_increment).
//   * Odometry: hal is planar (x, y, yaw; vx, vy, wz); z, roll, pitch and the covariances
//     are written as 0 and ignored on the way back.
//   * TofFrame -> PointCloud2: an organised cloud (height x width of the frame), fields
//     x, y, z, intensity (float32, point_step 16) in the camera optical frame, invalid
//     pixels NaN (is_dense false). The intrinsics are not in the message: to_hal() takes
//     them from TofOptions, or fits fx, cx, fy, cy to the cloud (exact for a pinhole
//     cloud without distortion; k1, k2 are lost); amplitude_max comes from TofOptions.
//   * ColourImage <-> Image: encoding bgr8 (to_hal also takes rgb8, bgra8, rgba8, mono8);
//     <-> CompressedImage: JPEG (lossy) by OpenCV; to_hal also decodes PNG. Only width
//     and height of the intrinsics travel; the rest come from the `intrinsics` argument.
//   * JointStates <-> JointState: names torso_yaw, neck_pan, neck_tilt (or the given
//     names); a joint missing from the message is valid = false; effort is not written.
#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

#include "drivers/ros2msg/messages.hpp"
#include "hal/types.hpp"

namespace att::ros2msg {

/// A message that cannot become the hal type: wrong sizes, an unknown encoding, a
/// cloud without x/y/z. The text names the message type and what is wrong.
class ConvertError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

Time to_ros_time(hal::Time t);
hal::Time to_hal_time(const Time& t);

// ---- sensor_msgs/LaserScan ----
void to_ros(const hal::LaserScan& in, LaserScan& out, std::string_view frame_id = {});
void to_hal(const LaserScan& in, hal::LaserScan& out);

// ---- nav_msgs/Odometry ----
struct OdomFrames {
  std::string odom = "odom";       ///< header.frame_id (empty: the sample's frame_id)
  std::string base = "base_link";  ///< child_frame_id
};
void to_ros(const hal::Odometry& in, Odometry& out, const OdomFrames& frames = {});
void to_hal(const Odometry& in, hal::Odometry& out);

// ---- ToF: sensor_msgs/PointCloud2, depth + intensity sensor_msgs/Image ----
struct TofOptions {
  const hal::Intrinsics* intrinsics = nullptr;  ///< null: fit them to the cloud
  float amplitude_max = 1.f;                    ///< hal::TofFrame::amplitude_max
};
void to_ros(const hal::TofFrame& in, PointCloud2& out, std::string_view frame_id = {});
void to_hal(const PointCloud2& in, hal::TofFrame& out, const TofOptions& opt = {});
/// Depth as 32FC1 metres (z, NaN where invalid) and amplitude as 32FC1.
void to_ros_depth(const hal::TofFrame& in, Image& depth, Image& intensity, std::string_view frame_id = {});
/// depth: 32FC1 (metres) or 16UC1 / mono16 (millimetres, 0 = invalid); intensity:
/// 32FC1, 16UC1 / mono16 or mono8, same size, or null (amplitude all 0).
void to_hal(const Image& depth, const Image* intensity, const hal::Intrinsics& intrinsics, hal::TofFrame& out,
            float amplitude_max = 1.f);

// ---- colour: sensor_msgs/Image, sensor_msgs/CompressedImage ----
void to_ros(const hal::ColourImage& in, Image& out, std::string_view frame_id = {});
void to_hal(const Image& in, hal::ColourImage& out, const hal::Intrinsics& intrinsics = {});
/// JPEG at `quality` (1..100).
void to_ros(const hal::ColourImage& in, CompressedImage& out, int quality = 90, std::string_view frame_id = {});
void to_hal(const CompressedImage& in, hal::ColourImage& out, const hal::Intrinsics& intrinsics = {});

// ---- sensor_msgs/JointState ----
using JointNames = std::array<std::string_view, hal::kJointCount>;
/// Writes the valid joints only (a JointState has no per-joint validity).
void to_ros(const hal::JointStates& in, JointState& out, std::string_view frame_id = {},
            const JointNames& names = hal::kJointNames);
void to_hal(const JointState& in, hal::JointStates& out, const JointNames& names = hal::kJointNames);

}  // namespace att::ros2msg
