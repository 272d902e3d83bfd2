#pragma once
// Scripted people and the robot's base trajectory as pure functions of simulated time
// (seconds since the scenario start). Internal to drivers/sim (World uses them), but
// public so that tests can check the kinematics directly.
// Frames: world (x, y on the floor, z up), metres, radians. Thread safety: all const
// member functions are safe to call concurrently.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/world.hpp"

namespace att::sim {

/// Planar pose (x, y, yaw) of the base from piecewise-constant velocities.
class RobotTrajectory {
 public:
  RobotTrajectory() = default;
  /// lin_scale / ang_scale multiply all velocities (odometry drift).
  RobotTrajectory(Eigen::Vector3d start, std::vector<RobotMotion> motion, double lin_scale = 1.0,
                  double ang_scale = 1.0);
  Eigen::Vector3d pose(double s) const;      ///< x, y, yaw at s
  Eigen::Vector2d velocity(double s) const;  ///< vx (base frame), wz

 private:
  Eigen::Vector3d start_{0, 0, 0};
  std::vector<RobotMotion> motion_;
  double lin_ = 1.0, ang_ = 1.0;
};

/// Articulated body at one instant. Index 0 = left, 1 = right.
struct BodyPose {
  bool present = false;
  Eigen::Vector3d root = Eigen::Vector3d::Zero();  ///< floor point under the pelvis
  double yaw = 0;                                  ///< body facing (world)
  double head_yaw = 0, head_pitch = 0;             ///< head facing (world yaw, pitch up +)
  Eigen::Vector3d pelvis, chest, neck_base, head, eye;
  std::array<Eigen::Vector3d, 2> hip, knee, ankle, toe;
  std::array<Eigen::Vector3d, 2> shoulder, elbow, wrist, fingertip;
  int gesture_arm = 1;
  GesturePhase phase = GesturePhase::kNone;
  int target = -1;  ///< index into Scenario::targets while pointing
  int object = -1;  ///< index into Scenario::objects while showing
  Eigen::Vector3d pointing_direction = Eigen::Vector3d::Zero();  ///< intended, eye -> fingertip
  std::optional<Eigen::Isometry3d> held_object_pose;             ///< object centre frame, +x towards robot
};

/// Body dimensions derived from height and build (anthropometric ratios of
/// Drillis & Contini; see docs/sim.md).
struct BodyDims {
  double height = 1.75;
  double hip_z = 0.93, knee_z = 0.5, ankle_z = 0.07;
  double thigh = 0.43, shank = 0.43;
  double hip_half_width = 0.09;
  double thigh_radius = 0.075, shank_radius = 0.074, foot_length = 0.26;  ///< shank = trouser leg
  double pelvis_z = 0.88, pelvis_rx = 0.12, pelvis_ry = 0.16, pelvis_rz = 0.2;
  double chest_z = 1.25, chest_rx = 0.12, chest_ry = 0.19, chest_rz = 0.26;
  double shoulder_z = 1.43, shoulder_half_width = 0.18;
  double upper_arm = 0.325, forearm = 0.255, hand = 0.19;
  double arm_radius = 0.045, forearm_radius = 0.037;
  double head_z = 1.64, head_rx = 0.1, head_ry = 0.078, head_rz = 0.115;
  double stride = 1.3;
};
BodyDims body_dims(const PersonSpec& p);

class PersonModel {
 public:
  /// index: position in Scenario::people (also the ground-truth id). robot: true base
  /// trajectory (people turn towards the robot and show objects to it).
  PersonModel(const Scenario& sc, int index, const RobotTrajectory& robot);

  BodyPose pose(double s) const;
  const PersonSpec& spec() const { return spec_; }
  const BodyDims& dims() const { return dims_; }
  int id() const { return index_; }
  /// Index of the face asset chosen for this person (see textures.hpp).
  int face_choice() const { return face_choice_; }
  /// Per-gesture angular error (rad) actually applied to the point action that is
  /// active at s (0 if none): angle between eye->target and the intended direction.
  double pointing_error_rad(double s) const;

 private:
  struct Segment {
    Action::Kind kind = Action::Kind::kStand;
    double t0 = 0, t1 = 0;
    Eigen::Vector2d p0 = Eigen::Vector2d::Zero();  ///< position at t0
    double yaw0 = 0, yaw1 = 0;                     ///< yaw at t0 / t1
    std::vector<Eigen::Vector2d> path;             ///< walk: p0, waypoints...
    std::vector<double> cum;                       ///< walk: cumulative length
    double speed = 1;
    double prep = 0, hold = 0, retr = 0;           ///< gestures
    int target = -1, object = -1;
    Eigen::Vector3d intended = Eigen::Vector3d::UnitX();  ///< point: intended direction in hold
    double error_rad = 0;
    double show_distance = 0.38;
    Eigen::Vector2d towards_robot = Eigen::Vector2d::UnitX();  ///< show: horizontal unit
  };

  void build_timeline(const Scenario& sc, const RobotTrajectory& robot);
  BodyPose neutral(const Segment& seg, double s) const;  ///< body, legs, rest arms, head
  void arm_rest(BodyPose& b, int arm) const;
  void head_towards(const BodyPose& b, const Eigen::Vector3d& target, double& rel_yaw, double& pitch) const;
  Eigen::Vector3d hold_eye(const BodyPose& b, const Eigen::Vector3d& target) const;
  void arm_point(BodyPose& b, int arm, const Eigen::Vector3d& dir) const;
  void arm_to_wrist(BodyPose& b, int arm, const Eigen::Vector3d& wrist, const Eigen::Vector3d& hand_dir) const;

  PersonSpec spec_;
  BodyDims dims_;
  int index_ = 0;
  int face_choice_ = 0;
  double gait_offset_ = 0;
  double forearm_follow_ = 0.35;  ///< 0 = forearm along the eye ray, 1 = along shoulder->wrist
  double end_time_ = 0;           ///< after this: standing (or gone if left)
  bool leaves_ = false;
  std::vector<Segment> segs_;
  std::vector<Eigen::Vector3d> targets_;
  std::vector<ObjectSpec> objects_;
};

}  // namespace att::sim
