#pragma once
// SimHead: the three head joints (torso yaw, neck pan, neck tilt) as position-controlled
// axes with limits, maximum speed and acceleration (trapezoidal velocity profile), for
// the lockstep simulator. (In real-time mode the CAN engineer's simulated CiA 402 drives
// take this role.) Units: rad, rad/s, rad/s^2, seconds. Not thread-safe: one owner.
#include <array>

#include "hal/geometry.hpp"
#include "hal/types.hpp"

namespace att::sim {

class SimHead {
 public:
  explicit SimHead(const std::array<hal::JointLimits, hal::kJointCount>& limits,
                   const std::array<double, hal::kJointCount>& start_rad = {});
  /// Latest command wins. Targets are clamped to the limits; max_velocity_rad_s = 0 means
  /// the joint's limit, larger values are capped at it. hold = decelerate and stop.
  void command(const hal::JointCommand& cmd);
  /// Advances the joints by dt seconds (dt >= 0; large steps are subdivided).
  void step(double dt_s);
  const std::array<double, hal::kJointCount>& positions() const { return pos_; }
  const std::array<double, hal::kJointCount>& velocities() const { return vel_; }
  const std::array<double, hal::kJointCount>& targets() const { return target_; }
  /// Joint states with the given header fields.
  hal::JointStates states(hal::Time stamp, std::uint64_t seq) const;

 private:
  void step_once(double dt);
  std::array<hal::JointLimits, hal::kJointCount> lim_;
  std::array<double, hal::kJointCount> pos_{}, vel_{}, target_{}, vmax_{};
  bool hold_ = false;
};

}  // namespace att::sim
