#include "drivers/sim/lockstep.hpp"

#include <cmath>
#include <limits>

namespace att::sim {

Lockstep::Lockstep(const World& world, LockstepOptions options)
    : world_(world), opt_(options), head_(world.geometry().limits) {
  if (opt_.duration_s < 0) opt_.duration_s = world.scenario().duration_s;
}

std::uint64_t Lockstep::run(LockstepVisitor& v) {
  const SensorProfiles& sp = world_.sensors();
  const bool enabled[kStreams] = {opt_.joints, opt_.odometry, opt_.laser_low, opt_.laser_high, opt_.tof, opt_.colour};
  const double rate[kStreams] = {opt_.joints_rate_hz, opt_.odometry_rate_hz, sp.laser_low.rate_hz,
                                 sp.laser_high.rate_hz, sp.tof.rate_hz, sp.colour.rate_hz};
  // Same default phases as the real-time devices (devices.cpp).
  const double phase[kStreams] = {0.0, 0.0, 0.0, 0.5 / sp.laser_high.rate_hz, 0.005, 0.02};
  std::uint64_t delivered = 0;
  for (;;) {
    int next = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int s = 0; s < kStreams; ++s) {
      if (!enabled[s]) continue;
      const double ts = phase[s] + static_cast<double>(k_[s]) / rate[s];
      if (ts < best) {  // strict: ties go to the lower stream index
        best = ts;
        next = s;
      }
    }
    if (next < 0 || best > opt_.duration_s) break;
    const hal::Time t = world_.stamp_at(best);
    if (!v.keep_running(t)) break;
    head_.step(best - now_s_);
    now_s_ = best;
    const std::uint64_t k = k_[next]++;
    switch (next) {
      case kJoints: v.on_joints(head_.states(t, k)); break;
      case kOdom: v.on_odometry(world_.odometry(t, k)); break;
      case kLow:
      case kHigh:
        world_.render_laser(t, next == kLow ? 0 : 1, k, scan_);
        v.on_laser(next == kLow ? 0 : 1, scan_);
        break;
      case kTof:
        world_.render_tof(t, head_.positions(), k, tof_);
        v.on_tof(tof_);
        break;
      case kColour:
        world_.render_colour(t, head_.positions(), k, colour_);
        v.on_colour(colour_);
        break;
      default: break;
    }
    ++delivered;
  }
  return delivered;
}

}  // namespace att::sim
