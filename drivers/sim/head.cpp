#include "drivers/sim/head.hpp"

#include <algorithm>
#include <cmath>

namespace att::sim {

namespace {
constexpr double kMaxSubstepS = 0.002;
}

SimHead::SimHead(const std::array<hal::JointLimits, hal::kJointCount>& limits,
                 const std::array<double, hal::kJointCount>& start_rad)
    : lim_(limits) {
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    pos_[j] = std::clamp(start_rad[j], lim_[j].min_rad, lim_[j].max_rad);
    target_[j] = pos_[j];
    vmax_[j] = lim_[j].max_velocity_rad_s;
  }
}

void SimHead::command(const hal::JointCommand& cmd) {
  hold_ = cmd.hold;
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    if (!cmd.hold && std::isfinite(cmd.target_rad[j])) {
      target_[j] = std::clamp(cmd.target_rad[j], lim_[j].min_rad, lim_[j].max_rad);
    }
    const double v = cmd.max_velocity_rad_s[j];
    vmax_[j] = v > 0 && std::isfinite(v) ? std::min(v, lim_[j].max_velocity_rad_s) : lim_[j].max_velocity_rad_s;
  }
}

void SimHead::step(double dt_s) {
  if (!(dt_s > 0)) return;
  const int n = static_cast<int>(std::ceil(dt_s / kMaxSubstepS));
  for (int i = 0; i < n; ++i) step_once(dt_s / n);
}

void SimHead::step_once(double dt) {
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    const double a = lim_[j].max_acceleration_rad_s2;
    double& x = pos_[j];
    double& v = vel_[j];
    if (hold_) {
      // Decelerate to a stop, then stay.
      const double dv = std::clamp(-v, -a * dt, a * dt);
      v += dv;
      x += v * dt;
      target_[j] = x;
    } else {
      const double e = target_[j] - x;
      // Fastest speed from which we can still stop at the target: v^2 = 2 a |e|.
      const double v_des = std::copysign(std::min(vmax_[j], std::sqrt(2 * a * std::abs(e))), e);
      v += std::clamp(v_des - v, -a * dt, a * dt);
      const double step = v * dt;
      if (std::abs(step) >= std::abs(e) && (e == 0 || std::signbit(step) == std::signbit(e)) &&
          std::abs(v) <= a * dt * 2 + 1e-9) {
        x = target_[j];
        v = 0;
      } else {
        x += step;
      }
    }
    if (x < lim_[j].min_rad || x > lim_[j].max_rad) {
      x = std::clamp(x, lim_[j].min_rad, lim_[j].max_rad);
      v = 0;
    }
  }
}

hal::JointStates SimHead::states(hal::Time stamp, std::uint64_t seq) const {
  hal::JointStates s;
  s.header.stamp = stamp;
  s.header.frame_id = "head";
  s.header.seq = seq;
  s.position_rad = pos_;
  s.velocity_rad_s = vel_;
  s.valid.fill(true);
  return s;
}

}  // namespace att::sim
