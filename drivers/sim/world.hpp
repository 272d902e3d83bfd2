#pragma once
// The simulated world: a scenario (room, targets, objects, robot motion, scripted
// people) evaluated as a pure function of simulated time t, plus seeded sensor noise.
// Everything here is const and thread-safe: the real-time sim drivers (one thread per
// device) and the lockstep evaluation loop call the same functions.
// Determinism: the same scenario, seed, t and head joints give the same bytes.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/scene.hpp"
#include "hal/geometry.hpp"
#include "hal/types.hpp"

namespace att::sim {

// ---------------------------------------------------------------- scenario ----

struct TargetSpec {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< world frame
};

struct ObjectSpec {
  std::string name;
  enum class Shape { kBox, kCylinder } shape = Shape::kBox;
  Eigen::Vector3d size_m{0.08, 0.08, 0.2};  ///< box: x,y,z; cylinder: diameter, diameter, height
  std::string texture;   ///< image file (relative to the scenario file) or "" for a procedural label
  Bgr colour;
  float reflectivity = 0.6f;
  std::optional<Eigen::Isometry3d> rest_pose;  ///< where it stands when not held (world)
};

struct Action {
  enum class Kind { kWalk, kStand, kTurnToRobot, kPoint, kShow, kLeave } kind = Kind::kStand;
  double duration_s = 1.0;                 ///< stand/turn/leave; point/show: total (derived if 0)
  std::vector<Eigen::Vector2d> waypoints;  ///< walk/leave
  double speed_m_s = 1.0;                  ///< walk/leave
  std::string target;                      ///< point
  std::string object;                      ///< show
  double preparation_s = 0;                ///< point: 0 = drawn per person
  double hold_s = 0;
  double retraction_s = 0;
};

struct PersonSpec {
  std::string name;
  double height_m = 1.75;
  double shoulder_width_m = 0.42;
  double girth_scale = 1.0;       ///< torso depth/width scale
  std::string face;               ///< photo file, "" = the world picks one per person
  Bgr shirt{60, 60, 160};
  Bgr trousers{60, 40, 30};
  Bgr hair{30, 40, 50};
  Bgr skin{150, 170, 210};        ///< (added) skin tone of face border, hands
  float clothing_reflectivity = 0.5f;
  double pointing_error_deg = 5.0;  ///< sd of the per-gesture angular error around eye-target
  bool right_handed = true;
  Eigen::Vector2d start_m{3, 0};
  double start_yaw_rad = 3.14159;
  double enter_time_s = 0.0;
  std::vector<Action> script;
};

struct RobotMotion {  ///< piecewise-constant base velocity, in the base frame
  double start_s = 0, duration_s = 0, vx_m_s = 0, wz_rad_s = 0;
};

struct Scenario {
  std::string name;
  std::string file;              ///< path it was loaded from ("" if built in code)
  std::uint64_t seed = 1;
  double duration_s = 30.0;
  Scene room;                    ///< static geometry (walls, furniture), world frame
  std::vector<TargetSpec> targets;
  std::vector<ObjectSpec> objects;
  Eigen::Vector3d robot_start{0, 0, 0};  ///< x, y, yaw
  std::vector<RobotMotion> robot_motion;
  double odometry_drift = 0.0;   ///< fraction of travelled distance / turned angle
  std::vector<PersonSpec> people;
  Light light;
  /// Further folders searched for <object name>.png when an object names no texture,
  /// after <scenario dir>/../objects (the daemon adds its data dirs' objects folders).
  std::vector<std::string> texture_dirs;
};

/// Loads config/scenarios/*.yaml. Throws config::ConfigError (file:line:key).
Scenario load_scenario(const std::string& path);

/// A wall as the scenario files write one: a vertical slab from floor point a to b
/// (world), height_m tall, thickness_m thick (centred on the line), added to s.boxes.
void add_wall(Scene& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double height_m, double thickness_m,
              const Material& m);

// ------------------------------------------------------------ ground truth ----

enum class GesturePhase { kNone, kPreparation, kHold, kRetraction };
const char* to_string(GesturePhase p);

struct PersonTruth {
  int id = 0;
  std::string name;
  bool present = false;                 ///< in the world (entered, not left)
  Eigen::Vector3d position_m;           ///< floor point under the torso, world
  Eigen::Vector3d velocity_m_s;
  double yaw_rad = 0;                   ///< facing direction
  Eigen::Vector3d head_m, eye_m;        ///< head centre; midpoint between the eyes
  Eigen::Vector3d shoulder_m, elbow_m, hand_m, fingertip_m;  ///< the gesturing arm
  double height_m = 0;
  GesturePhase phase = GesturePhase::kNone;
  std::string pointed_target;           ///< during a point action
  Eigen::Vector3d pointing_direction;   ///< unit, eye -> fingertip direction the human intends (incl. error)
  std::string shown_object;             ///< during a show action
  Eigen::Vector3d shown_object_m;       ///< its centre
  bool face_towards_robot = false;
};

struct GroundTruth {
  hal::Time stamp{};
  Eigen::Isometry3d world_to_base = Eigen::Isometry3d::Identity();  ///< robot's true pose (base in world)
  std::vector<PersonTruth> persons;
  /// JSON line for --ground-truth output.
  std::string to_json() const;
};

// ------------------------------------------------------------------ sensors ----

struct LaserProfile {  ///< Hokuyo UTM-30LX defaults
  double fov_deg = 270.0, resolution_deg = 0.25, rate_hz = 40.0, range_max_m = 30.0;
  double range_min_m = 0.023, noise_sd_m = 0.01;
};

struct TofProfile {  ///< MESA SR4000 defaults; see tof_profile_modern()
  int width = 176, height = 144;
  double hfov_deg = 43.6, vfov_deg = 34.6, rate_hz = 30.0, unambiguous_range_m = 5.0;
  double noise_sd_at_1m_m = 0.005;   ///< grows with r^2, falls with sqrt(amplitude)
  double amplitude_min = 0.02;       ///< below: invalid pixel
};
TofProfile tof_profile_sr4000();
TofProfile tof_profile_modern();  ///< 512 x 424, 70 x 60 deg
/// (added) Pinhole intrinsics of a profile, as render.hpp defines them:
/// fx = (w/2)/tan(hfov/2), fy = (h/2)/tan(vfov/2) (colour: fy = fx), cx = (w-1)/2, cy = (h-1)/2.
hal::Intrinsics tof_intrinsics(const TofProfile& p);

struct ColourProfile {
  int width = 640, height = 480;
  double hfov_deg = 60.0, rate_hz = 30.0;
  double noise_sd = 2.0;  ///< grey levels
};

/// (added) See tof_intrinsics().
hal::Intrinsics colour_intrinsics(const ColourProfile& p);

struct SensorProfiles {
  LaserProfile laser_low, laser_high;
  TofProfile tof;
  ColourProfile colour;
};

// -------------------------------------------------------------------- world ----

class World {
 public:
  World(Scenario scenario, hal::RobotGeometry geometry, SensorProfiles sensors);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scenario& scenario() const;
  /// Objects no texture image was found for: rendered with a plain name label.
  std::vector<std::string> label_textured_objects() const;
  const hal::RobotGeometry& geometry() const;
  const SensorProfiles& sensors() const;
  /// Time origin: sim time s corresponds to hal::Time(t0) + s.
  hal::Time t0() const;
  void set_t0(hal::Time t0);

  /// Flatten the world (room + people + objects) at time t. Texture pointers in the
  /// scene stay valid for the World's lifetime. Heads carry the frontal face texture.
  Scene scene(hal::Time t) const;
  /// (added) Like scene(), but each head shows the face as seen from viewpoint_m
  /// (world): frontal within 55 deg of the face direction, the profile photo (mirrored
  /// for the left side) up to 120 deg, hair beyond. For a profile view the head
  /// ellipsoid is re-expressed rotated by +-90 deg about its z axis (same solid), so
  /// that the renderer's "+x face projection" lands on the side the viewer sees.
  Scene scene_for_view(hal::Time t, const Eigen::Vector3d& viewpoint_m) const;
  /// (added) Simulated seconds since the scenario start for a timestamp.
  double sim_seconds(hal::Time t) const;
  /// (added) Timestamp of a simulated second.
  hal::Time stamp_at(double sim_s) const;
  /// Robot base pose in the world at t (true) and the odometry reading (with drift).
  Eigen::Isometry3d base_pose(hal::Time t) const;
  hal::Odometry odometry(hal::Time t, std::uint64_t seq) const;
  GroundTruth ground_truth(hal::Time t) const;

  /// which: 0 = low laser (legs), 1 = high laser (torsos).
  void render_laser(hal::Time t, int which, std::uint64_t seq, hal::LaserScan& out) const;
  /// q: head joints (torso yaw, neck pan, neck tilt) at t.
  void render_tof(hal::Time t, const std::array<double, hal::kJointCount>& q, std::uint64_t seq,
                  hal::TofFrame& out) const;
  void render_colour(hal::Time t, const std::array<double, hal::kJointCount>& q, std::uint64_t seq,
                     hal::ColourImage& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace att::sim
