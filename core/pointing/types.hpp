#pragma once
// Value types of the pointing pipeline. Frames: "optical" = the ToF camera's optical
// frame of the frame being processed (z forward, x right, y down); "odom" = the
// odometry frame (x, y on the floor, z up) given by the caller's odom_T_optical.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "hal/time.hpp"

namespace att::core::pointing {

/// A pointing target (odom frame).
struct Target {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

/// A half-line: origin + s * direction, s >= 0; direction is a unit vector.
struct Ray {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
};

/// Target nearest to a ray. name empty = no target (none in front of the person, or the
/// best one farther than TargetParams::max_distance_m from the ray).
struct TargetMatch {
  std::string name;
  double distance_m = 0;   ///< shortest distance target <-> ray line (paper's e_d)
  double angle_rad = 0;    ///< angle between the ray and origin -> target (paper's e_theta)
  bool found() const { return !name.empty(); }
};

/// Gesture phases (paper V-4); kRest = between gestures.
enum class Phase { kRest = 0, kPreparation = 1, kHold = 2, kRetraction = 3 };
inline constexpr int kPhaseCount = 4;
const char* to_string(Phase p);

/// Feature vector f = (r, phi, v) of paper V-4.
struct Features {
  double r_m = 0;        ///< head - hand distance
  double phi_rad = 0;    ///< angle between the arm (shoulder -> hand) and the downward body axis
  double v_m_s = 0;      ///< hand speed
  bool valid = false;    ///< false = no arm found in this frame
};

/// One detected pointing gesture (reported once per hold phase). Everything in odom.
struct PointingGesture {
  hal::Time stamp{};             ///< ToF frame stamp at which the hold phase was confirmed
  std::uint64_t seq = 0;         ///< that frame's sequence number
  Ray eye_hand;                  ///< head centroid -> hand (paper V-5)
  Ray elbow_hand;                ///< elbow -> hand (paper V-5)
  TargetMatch target;            ///< by the primary ray (TargetParams::use_eye_hand)
  TargetMatch eye_hand_target;   ///< nearest target to each ray
  TargetMatch elbow_hand_target;
  Eigen::Vector3d head_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d shoulder_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_m = Eigen::Vector3d::Zero();
  int hold_frames = 0;           ///< frames averaged into the rays
  int track_id = -1;             ///< person track id: filled by the daemon, -1 = unknown
};

/// Nearest target to a ray among those in front of its origin (positive projection).
/// Paper V-5: "the target with the minimum distance to the pointing vector".
TargetMatch match_target(const Ray& ray, const std::vector<Target>& targets, double max_distance_m);

/// Distance and angle of point p from a ray (distance to the infinite line, angle to
/// the direction origin -> p, in [0, pi]).
void ray_point_error(const Ray& ray, const Eigen::Vector3d& p, double& distance_m, double& angle_rad);

}  // namespace att::core::pointing
