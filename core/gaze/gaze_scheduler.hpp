#pragma once
// Active gaze for person verification (paper Sec. III-C).
//
// Among all tracks the scheduler selects the most important one; importance is a linear
// combination of the paper's criteria (each a score in [0, 1], see the free functions):
//   + w_angle          * angle_score          low horizontal angle from the current view
//   + w_communication  * communication_score  near the close-range communication region
//   + w_verification   * verification_score   verified persons below target_verifications
//   + w_unviewed       * unviewed_score       at least one view on every track
//   - w_discount       * discount_score       viewed often without being verified
// The selected track is looked at (and followed) for dwell_s; then the visit is
// reported (GazeDecision::viewed: the caller calls PersonTracker::on_viewed) and the
// choice is made again.
//
// Overrides, in order of precedence:
//   1. look_at (a person id or a point in odom, until a time): the command socket;
//   2. gesture focus (one or two points in base, until a time): the pointing/showing
//      recognisers keep the face and the hand inside the ToF camera's field of view;
//   3. the scheduler above; with no tracks the head looks straight ahead.
//
// Output: a hal::JointCommand (torso yaw, neck pan, neck tilt) within
// RobotGeometry::limits. The horizontal angle is split between torso yaw
// (torso_share) and neck pan; tilt aims at the track's face height (or
// default_head_height_m while unknown). Positive tilt looks down (rotation about y).
// Thread safety: none (one owner thread). No allocation in update() (apart from the
// first calls), no I/O, no clocks: time comes in.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/people/track.hpp"
#include "hal/geometry.hpp"
#include "hal/types.hpp"

namespace att::core::gaze {

struct GazeParams {
  // Weights of the importance criteria (paper III-C names the criteria, not the weights).
  double w_angle = 1.0;
  double w_communication = 1.0;
  double w_verification = 0.5;
  double w_unviewed = 1.5;
  double w_discount = 1.0;
  int target_verifications = 3;     ///< verified persons are re-verified up to this count
  int discount_views = 3;           ///< views without verification until the discount is full
  // Close-range communication region: a disc in front of the robot (base frame).
  double comm_center_x_m = 1.0;
  double comm_center_y_m = 0.0;
  double comm_radius_m = 0.6;
  double comm_falloff_m = 1.5;      ///< score = exp(-distance outside the disc / falloff)
  double max_range_m = 8.0;         ///< tracks farther away are ignored
  double dwell_s = 1.0;             ///< time on a selected track before re-deciding
  double default_head_height_m = 1.6;  ///< tilt target while the face height is unknown
  double torso_share = 0.3;         ///< fraction of the horizontal angle for the torso yaw
  // ToF field of view (gesture mode keeps its points inside this, minus the margin).
  double tof_hfov_rad = 0.761;      ///< 43.6 deg (SR4000)
  double tof_vfov_rad = 0.604;      ///< 34.6 deg
  double fov_margin_rad = 0.08;
  double velocity_scale = 1.0;      ///< fraction of the joints' max velocity to command
};

// ---- the criteria, each in [0, 1] ----
/// 1 - |wrap(track_yaw - view_yaw)| / pi.
double angle_score(double track_yaw_rad, double view_yaw_rad);
/// exp(-d / falloff), d = distance of the track from the communication disc (0 inside).
double communication_score(const Eigen::Vector2d& track_base_m, const GazeParams& p);
/// Verified tracks: (target - verifications) / target, clamped to [0, 1]; else 0.
double verification_score(const people::Track& t, const GazeParams& p);
/// 1 if the track was never viewed.
double unviewed_score(const people::Track& t);
/// Candidates: min(1, times_viewed / discount_views); verified: 0.
double discount_score(const people::Track& t, const GazeParams& p);

struct GazeDecision {
  enum class Mode { kIdle, kScheduled, kLookAtPerson, kLookAtPoint, kGesture };
  Mode mode = Mode::kIdle;
  std::optional<std::uint32_t> target;   ///< selected / looked-at track
  std::optional<std::uint32_t> viewed;   ///< a visit ended: call tracker.on_viewed(*viewed)
  Eigen::Vector3d aim_base_m = Eigen::Vector3d::Zero();  ///< point the camera aims at
  double importance = 0.0;
  hal::JointCommand command;
};
const char* to_string(GazeDecision::Mode m);

class GazeScheduler {
 public:
  GazeScheduler(GazeParams params, hal::RobotGeometry geometry);

  /// One control step. q_now: measured joints (torso yaw, neck pan, tilt); odom_T_base:
  /// current base pose (for look_at points given in odom). tracks: position_base_m must
  /// be current.
  GazeDecision update(hal::Time t, const people::Tracks& tracks, const std::array<double, hal::kJointCount>& q_now,
                      const Eigen::Isometry3d& odom_T_base);

  /// Importance of one track for the current horizontal view direction (base frame).
  double importance(const people::Track& t, double view_yaw_rad) const;

  void look_at_person(std::uint32_t id, hal::Time until);
  void look_at_point(const Eigen::Vector3d& point_odom_m, hal::Time until);
  void cancel_look_at();
  /// Gesture mode: keep these (1 or 2, base frame; more are ignored) points in the ToF
  /// field of view until `until`. The first point wins if both cannot fit.
  void set_gesture_focus(const std::vector<Eigen::Vector3d>& points_base_m, hal::Time until);
  /// Gesture mode for one person (paper III-C for gestures): aim the ToF camera so that
  /// the head (face) and the hand / shown object (base frame) are both inside its field
  /// of view (minus fov_margin_rad), computed through the real camera pose
  /// (RobotGeometry::base_to_tof_optical), within the joint limits, until `until`. If
  /// both cannot fit, the head stays inside. Same as set_gesture_focus({head, hand}).
  void attend_gesture(const Eigen::Vector3d& head_base_m, const Eigen::Vector3d& hand_base_m, hal::Time until);
  void clear_gesture_focus();
  bool gesture_focus_active(hal::Time t) const { return gesture_n_ > 0 && t < gesture_until_; }

  /// Replaces the parameters (live reload from the owning thread, between updates).
  /// The current selection and overrides are kept.
  void set_params(const GazeParams& p) { p_ = p; }

  /// Joint targets (clamped) that aim the camera at a base-frame point from q_now.
  std::array<double, hal::kJointCount> aim(const Eigen::Vector3d& p_base) const;

  const GazeParams& params() const { return p_; }

 private:
  hal::JointCommand command(hal::Time t, const std::array<double, hal::kJointCount>& q) const;
  /// (yaw, pitch-down) of a base point seen from the head.
  Eigen::Vector2d angles(const Eigen::Vector3d& p_base) const;
  std::array<double, hal::kJointCount> from_angles(double yaw, double tilt) const;
  /// Joint targets for the gesture focus points (see attend_gesture).
  std::array<double, hal::kJointCount> aim_gesture() const;

  GazeParams p_;
  hal::RobotGeometry g_;
  Eigen::Vector3d head_base_;  // neck position (z) at zero joints, for aiming
  // look_at
  enum class LookAt { kNone, kPerson, kPoint } look_kind_ = LookAt::kNone;
  std::uint32_t look_id_ = 0;
  Eigen::Vector3d look_point_odom_ = Eigen::Vector3d::Zero();
  hal::Time look_until_{};
  // gesture
  std::array<Eigen::Vector3d, 2> gesture_pts_{};
  int gesture_n_ = 0;
  hal::Time gesture_until_{};
  // schedule
  std::optional<std::uint32_t> current_;
  hal::Time selected_at_{};
};

}  // namespace att::core::gaze
