#pragma once
// The perceived scene as ROS 2 messages, for every sink that shows it (the Foxglove
// live view, the ROS 2 layer, recordings): one encoder of the daemon's state into
// drivers/ros2msg types, so all of them show the same frames, markers and log lines.
//
//   SceneBuilder scene(settings.geometry, {.origin = ctx.origin, .epoch_ns = 0});
//   scene.tf(odom, joints, tracks, stamp)   -> tf2_msgs/TFMessage
//       odom -> base_link (odometry), base_link -> laser_low / laser_high (mounts),
//       base_link -> torso_yaw_link -> neck_pan_link -> neck_tilt_link (joint states),
//       neck_tilt_link -> colour_optical / tof_optical (mounts), odom -> body_<id> per track
//   scene.persons(tracks, stamp)            -> visualization_msgs/MarkerArray
//       per track: a cylinder (ns "persons") and its id text (ns "person_ids"), coloured
//       by state (candidate grey-blue, verified green), a velocity arrow (ns
//       "velocity"); a track that is gone gets DELETE for each of its markers, once.
//   scene.on_event(e)                       -> MarkerArray (may be empty)
//       pointing: the ray from the eye through the hand (ns "pointing_rays", ARROW) and
//       the target (ns "pointing_targets", SPHERE) when it matched one; showing: the
//       object's box (ns "shown_objects", CUBE) and its name (ns "shown_names").
//   scene.expire(now)                       -> MarkerArray: DELETE of every gesture
//       marker older than gesture_hold (it is shown that long after its event)
//   scene.log(e)                            -> rcl_interfaces/Log, the console line
//
// Time: a ROS stamp is `epoch_ns + (t - origin)`: with epoch_ns = 0 (fake mode) it is
// the simulated time since the scenario start; on the robot pass the wall clock at
// `origin` (wall_epoch_ns()) so stamps are dates. Not thread-safe: one builder per sink
// thread. Allocates (it builds messages); never for a real-time thread.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/people/track.hpp"
#include "daemon/events.hpp"
#include "drivers/ros2msg/messages.hpp"
#include "hal/geometry.hpp"
#include "hal/types.hpp"

namespace att::daemon {

/// Frame names of the scene (REP 105 where one applies).
struct SceneFrames {
  std::string odom = "odom";
  std::string base = "base_link";
  std::string laser_low = "laser_low";
  std::string laser_high = "laser_high";
  std::string torso = "torso_yaw_link";
  std::string neck_pan = "neck_pan_link";
  std::string neck_tilt = "neck_tilt_link";
  std::string colour = "colour_optical";
  std::string tof = "tof_optical";
  std::string body_prefix = "body_";
};

struct SceneParams {
  hal::Time origin{};        ///< t = 0 of the ROS stamps when epoch_ns = 0
  std::int64_t epoch_ns = 0; ///< ROS time of `origin` (0: simulated time)
  double gesture_hold_s = 3.0;  ///< how long a gesture's markers stay
  double person_height_m = 1.7;
  double person_radius_m = 0.25;
  SceneFrames frames;
};

/// The wall clock (ns since 1970) at steady-clock time `at`.
std::int64_t wall_epoch_ns(hal::Time at);

class SceneBuilder {
 public:
  SceneBuilder(const hal::RobotGeometry& geometry, SceneParams params);

  const SceneParams& params() const { return p_; }
  ros2msg::Time stamp(hal::Time t) const;
  hal::Time from_stamp(const ros2msg::Time& s) const;

  /// Every transform of the scene at `t`; without odometry odom -> base_link is the
  /// identity, without joint states the joints are at 0.
  ros2msg::TFMessage tf(const hal::Odometry* odom, const hal::JointStates* joints, const core::people::Tracks& tracks,
                        hal::Time t) const;
  /// Persons of this track list, and DELETEs for the tracks of the previous call that are gone.
  ros2msg::MarkerArray persons(const core::people::Tracks& tracks, hal::Time t);
  /// The markers of a gesture event (empty for other events).
  ros2msg::MarkerArray on_event(const Event& e);
  /// DELETE of the gesture markers that have been shown gesture_hold_s by `now`.
  ros2msg::MarkerArray expire(hal::Time now);
  /// DELETE of every marker shown and not yet deleted (a sink that stops showing).
  ros2msg::MarkerArray clear();
  /// The event as a log line (level: faults WARN, an end of data INFO, others INFO).
  ros2msg::Log log(const Event& e) const;

  /// Markers currently shown (persons and gestures), for tests and status.
  std::size_t shown() const { return shown_persons_.size() * 3 + gestures_.size(); }

 private:
  struct Shown {
    std::string ns;
    std::int32_t id;
    hal::Time until;
  };
  ros2msg::Marker base_marker(const std::string& ns, std::int32_t id, std::int32_t type, hal::Time t) const;
  ros2msg::Marker deletion(const std::string& ns, std::int32_t id, hal::Time t) const;

  hal::RobotGeometry g_;
  SceneParams p_;
  std::set<std::uint32_t> shown_persons_;
  std::vector<Shown> gestures_;
  std::int32_t next_gesture_id_ = 1;
  hal::Time last_t_{};  ///< newest stamp seen (the stamp of clear()'s DELETEs)
};

}  // namespace att::daemon
