#include "hal/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace att::hal {

Intrinsics intrinsics_from_fov(int width, int height, double hfov_deg, double vfov_deg) {
  constexpr double kHalfDegToRad = M_PI / 360.0;
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(hfov_deg * kHalfDegToRad);
  k.fy = vfov_deg > 0 ? 0.5 * height / std::tan(vfov_deg * kHalfDegToRad) : k.fx;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Isometry3d Mount::transform() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = xyz_m;
  t.linear() = (Eigen::AngleAxisd(rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy_rad.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy_rad.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

Eigen::Isometry3d optical_to_body() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // columns: optical x (right) = body -y, optical y (down) = body -z, optical z = body x
  t.linear() << 0, 0, 1,   //
      -1, 0, 0,            //
      0, -1, 0;
  return t;
}

RobotGeometry::RobotGeometry() {
  laser_low.xyz_m = {0.20, 0.0, 0.24};
  laser_high.xyz_m = {0.10, 0.0, 0.80};
  torso_yaw.xyz_m = {0.0, 0.0, 0.90};
  neck_pan.xyz_m = {0.0, 0.0, 0.45};
  neck_tilt.xyz_m = {0.0, 0.0, 0.05};
  colour_camera.xyz_m = {0.08, 0.0, 0.06};
  tof_camera.xyz_m = {0.08, 0.0, 0.0};
  limits[0] = {-1.57, 1.57, 0.8, 2.0};
  limits[1] = {-1.57, 1.57, 2.0, 6.0};
  limits[2] = {-0.6, 0.6, 2.0, 6.0};
}

Eigen::Isometry3d RobotGeometry::base_to_head(const std::array<double, kJointCount>& q) const {
  const Eigen::Isometry3d yaw(Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitZ()));
  const Eigen::Isometry3d pan(Eigen::AngleAxisd(q[1], Eigen::Vector3d::UnitZ()));
  const Eigen::Isometry3d tilt(Eigen::AngleAxisd(q[2], Eigen::Vector3d::UnitY()));
  return torso_yaw.transform() * yaw * neck_pan.transform() * pan * neck_tilt.transform() * tilt;
}

Eigen::Isometry3d RobotGeometry::base_to_colour_optical(const std::array<double, kJointCount>& q) const {
  return base_to_head(q) * colour_camera.transform() * optical_to_body();
}

Eigen::Isometry3d RobotGeometry::base_to_tof_optical(const std::array<double, kJointCount>& q) const {
  return base_to_head(q) * tof_camera.transform() * optical_to_body();
}

Eigen::Isometry3d odom_to_base(const Odometry& o) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(o.x_m, o.y_m, 0.0);
  t.linear() = Eigen::AngleAxisd(o.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

void JointHistory::push(const JointStates& s) {
  std::lock_guard<std::mutex> l(m_);
  ring_[head_] = s;
  head_ = (head_ + 1) % kCapacity;
  size_ = std::min(size_ + 1, kCapacity);
}

std::optional<JointStates> JointHistory::latest() const {
  std::lock_guard<std::mutex> l(m_);
  if (size_ == 0) return std::nullopt;
  return ring_[(head_ + kCapacity - 1) % kCapacity];
}

std::optional<std::array<double, kJointCount>> JointHistory::at(Time t) const {
  std::lock_guard<std::mutex> l(m_);
  if (size_ == 0) return std::nullopt;
  auto idx = [&](std::size_t k) { return (head_ + kCapacity - size_ + k) % kCapacity; };  // k=0 oldest
  const JointStates& oldest = ring_[idx(0)];
  const JointStates& newest = ring_[idx(size_ - 1)];
  if (t <= oldest.header.stamp) return oldest.position_rad;
  if (t >= newest.header.stamp) return newest.position_rad;
  // binary search for the first sample with stamp > t
  std::size_t lo = 0, hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (ring_[idx(mid)].header.stamp <= t) lo = mid; else hi = mid;
  }
  const JointStates& a = ring_[idx(lo)];
  const JointStates& b = ring_[idx(hi)];
  const double span = to_seconds(b.header.stamp - a.header.stamp);
  const double w = span > 0 ? to_seconds(t - a.header.stamp) / span : 0.0;
  std::array<double, kJointCount> q{};
  for (std::size_t j = 0; j < kJointCount; ++j) q[j] = a.position_rad[j] + w * (b.position_rad[j] - a.position_rad[j]);
  return q;
}

}  // namespace att::hal
