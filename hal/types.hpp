#pragma once
// Value types exchanged between drivers, algorithms and the daemon.
// Conventions (REP 103): SI units, right-handed frames; base frame x forward, y left,
// z up; camera optical frames z forward, x right, y down. Angles in radians.
// Every sample starts with a SampleHeader. Buffers are std::vector so that a consumer
// can preallocate (reserve) once and copy-assign without allocating afterwards.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "hal/time.hpp"

namespace att::hal {

/// Fixed-capacity frame name: copying a header never allocates.
class FrameId {
 public:
  static constexpr std::size_t kCapacity = 31;
  FrameId() { buf_.fill('\0'); }
  FrameId(std::string_view s) {  // NOLINT(google-explicit-constructor)
    buf_.fill('\0');
    std::memcpy(buf_.data(), s.data(), s.size() < kCapacity ? s.size() : kCapacity);
  }
  FrameId(const std::string& s) : FrameId(std::string_view(s)) {}  // NOLINT(google-explicit-constructor)
  FrameId(const char* s) : FrameId(std::string_view(s)) {}         // NOLINT(google-explicit-constructor)
  std::string str() const { return std::string(view()); }
  std::string_view view() const { return std::string_view(buf_.data()); }
  bool operator==(const FrameId& o) const { return view() == o.view(); }

 private:
  std::array<char, kCapacity + 1> buf_;
};

/// Common header of every sample. `stamp` is the monotonic acquisition time, taken
/// before parsing (for the sim: the simulated time the sample shows).
struct SampleHeader {
  Time stamp{};
  FrameId frame_id;
  std::uint64_t seq = 0;
};

/// One planar laser scan (sensor frame: x forward, y left, z up). Beam i points at
/// angle_min_rad + i * angle_increment_rad. A range that is not finite, or outside
/// [range_min_m, range_max_m], means "no return".
struct LaserScan {
  SampleHeader header;
  float angle_min_rad = 0.f;
  float angle_increment_rad = 0.f;
  float range_min_m = 0.f;
  float range_max_m = 0.f;
  float time_increment_s = 0.f;  ///< time between beams
  std::vector<float> ranges_m;
  std::vector<float> intensities;  ///< empty if the scanner gives none

  float angle(std::size_t i) const { return angle_min_rad + static_cast<float>(i) * angle_increment_rad; }
  bool valid(std::size_t i) const {
    const float r = ranges_m[i];
    return r >= range_min_m && r <= range_max_m;  // false for NaN/inf
  }
};

/// Pinhole intrinsics (pixels), optional radial distortion k1,k2 (not applied by core).
struct Intrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0;
};

/// Time-of-Flight frame in the camera optical frame. depth_m is the z coordinate
/// (not radial distance) per pixel, row-major, 0 or NaN for invalid pixels.
/// amplitude is the modulation amplitude (arbitrary units, >= 0).
struct TofFrame {
  SampleHeader header;
  Intrinsics intrinsics;
  std::vector<float> depth_m;
  std::vector<float> amplitude;
  float amplitude_max = 1.f;  ///< nominal full-scale amplitude, for display/normalising
  bool valid(int u, int v) const {
    const float d = depth_m[static_cast<std::size_t>(v) * intrinsics.width + u];
    return d > 0.f && d == d;
  }
};

/// Colour image, 8-bit BGR interleaved (OpenCV order), row-major, stride = 3 * width.
struct ColourImage {
  SampleHeader header;
  Intrinsics intrinsics;
  std::vector<std::uint8_t> bgr;
};

/// The robot's three head joints, in this order everywhere.
enum class Joint : std::uint8_t { kTorsoYaw = 0, kNeckPan = 1, kNeckTilt = 2 };
inline constexpr std::size_t kJointCount = 3;
inline constexpr std::array<std::string_view, kJointCount> kJointNames{"torso_yaw", "neck_pan", "neck_tilt"};

/// Measured joint state. position in rad, velocity in rad/s.
struct JointStates {
  SampleHeader header;
  std::array<double, kJointCount> position_rad{};
  std::array<double, kJointCount> velocity_rad_s{};
  std::array<bool, kJointCount> valid{};
};

/// Position command for the head joints. hold = stop where you are (ignores targets).
struct JointCommand {
  SampleHeader header;
  std::array<double, kJointCount> target_rad{};
  std::array<double, kJointCount> max_velocity_rad_s{};  ///< 0 = driver default
  bool hold = false;
};

/// Base pose in the odometry frame (planar) and its velocity in the base frame.
struct Odometry {
  SampleHeader header;
  double x_m = 0, y_m = 0, yaw_rad = 0;
  double vx_m_s = 0, vy_m_s = 0, wz_rad_s = 0;
};

}  // namespace att::hal
