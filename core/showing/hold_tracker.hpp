#pragma once
// Tracks the shown-object candidate over frames (constant-velocity Kalman filter in the
// odom frame, nearest-neighbour association with a gate, as in paper III-A for persons)
// and detects the hold: over a window of hold_time_s of associated measurements, the
// least-squares velocity is below max_hold_speed_m_s and most centres lie within
// hold_radius_m of their median (robust to single-frame jumps of the cluster centre). Pure: time comes from the caller's sample stamps.
#include <Eigen/Core>
#include <deque>
#include <optional>
#include <utility>

#include "core/showing/params.hpp"
#include "hal/time.hpp"

namespace att::core::showing {

class HoldTracker {
 public:
  explicit HoldTracker(TrackParams p = {}) : p_(p) {}

  enum class Event { kNone, kHoldStarted };

  /// One frame: the candidate's centre in odom, or nullopt if there is none. Returns
  /// kHoldStarted exactly once per hold (the frame on which the hold time is reached);
  /// after that a new event needs the object to move rearm_distance_m away, or the track
  /// to be lost and found again.
  Event update(hal::Time t, const std::optional<Eigen::Vector3d>& measurement_odom);

  bool tracking() const { return active_; }
  bool holding() const { return active_ && still_since_.has_value(); }
  /// Seconds the candidate has been held still (0 if not holding).
  double held_s() const;
  /// Seconds since the track was started (the gesture's start as we see it).
  double tracked_s() const;
  hal::Time track_start() const { return start_; }
  Eigen::Vector3d position() const { return x_.head<3>(); }
  Eigen::Vector3d velocity() const { return x_.tail<3>(); }
  double speed() const { return x_.tail<3>().norm(); }
  void reset() { active_ = false; }

 private:
  void predict(double dt);
  bool window_still() const;
  std::deque<std::pair<double, Eigen::Vector3d>> window_;  // (seconds, measured centre)
  TrackParams p_;
  bool active_ = false;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> P_ = Eigen::Matrix<double, 6, 6>::Identity();
  hal::Time last_{}, last_seen_{}, start_{}, now_{};
  std::optional<hal::Time> still_since_;
  bool fired_ = false;
  Eigen::Vector3d fired_at_ = Eigen::Vector3d::Zero();
  int updates_ = 0;
};

}  // namespace att::core::showing
