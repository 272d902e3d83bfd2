#pragma once
// Robot geometry: fixed mounts and the head's kinematic chain
//   base -> torso_yaw (rot z) -> neck_pan (rot z) -> neck_tilt (rot y) -> camera
// and the camera pose at a sensor timestamp, interpolated from the joint history
// (the head moves while images arrive).
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <mutex>
#include <optional>

#include "hal/types.hpp"

namespace att::hal {

/// A mount as the config writes it: translation (m) and roll/pitch/yaw (rad, applied
/// as R = Rz(yaw) * Ry(pitch) * Rx(roll)).
struct Mount {
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Isometry3d transform() const;
};

/// Rotation from a body frame (x forward, y left, z up) to a camera optical frame
/// (z forward, x right, y down): p_body = kOpticalToBody * p_optical.
Eigen::Isometry3d optical_to_body();

struct JointLimits {
  double min_rad = -1.0;
  double max_rad = 1.0;
  double max_velocity_rad_s = 1.0;
  double max_acceleration_rad_s2 = 2.0;
};

struct RobotGeometry {
  Mount laser_low;    ///< base -> low laser (legs), default z = 0.24 m
  Mount laser_high;   ///< base -> high laser (torsos), default z = 0.80 m
  Mount torso_yaw;    ///< base -> torso yaw joint frame (before the joint rotation)
  Mount neck_pan;     ///< torso yaw link -> neck pan joint frame
  Mount neck_tilt;    ///< neck pan link -> neck tilt joint frame
  Mount colour_camera;  ///< neck tilt link -> colour camera body frame (x forward)
  Mount tof_camera;     ///< neck tilt link -> ToF camera body frame (x forward)
  std::array<JointLimits, kJointCount> limits{};

  RobotGeometry();  ///< sensible defaults for the paper's robot

  /// base -> neck tilt link at the given joint positions.
  Eigen::Isometry3d base_to_head(const std::array<double, kJointCount>& q_rad) const;
  /// base -> camera optical frame (z forward) for the colour or ToF camera.
  Eigen::Isometry3d base_to_colour_optical(const std::array<double, kJointCount>& q_rad) const;
  Eigen::Isometry3d base_to_tof_optical(const std::array<double, kJointCount>& q_rad) const;
};

/// Planar pose helper: odom -> base from an odometry sample.
Eigen::Isometry3d odom_to_base(const Odometry& odom);

/// Ring of recent joint states, for "where was the head at time t".
/// Thread-safe (a short mutex; not used on the sensor-to-tracker hot path).
class JointHistory {
 public:
  static constexpr std::size_t kCapacity = 512;
  void push(const JointStates& s);
  /// Joint positions at t, linearly interpolated; clamps to the oldest/newest sample
  /// (nullopt if empty).
  std::optional<std::array<double, kJointCount>> at(Time t) const;
  std::optional<JointStates> latest() const;

 private:
  mutable std::mutex m_;
  std::array<JointStates, kCapacity> ring_{};
  std::size_t head_ = 0;  // next write
  std::size_t size_ = 0;
};

/// Pinhole intrinsics of an ideal camera (principal point at the image centre, no
/// distortion) from its field of view. vfov_deg <= 0 means square pixels (fy = fx).
Intrinsics intrinsics_from_fov(int width, int height, double hfov_deg, double vfov_deg = 0.0);

}  // namespace att::hal
