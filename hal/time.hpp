#pragma once
// Time for every sample: a monotonic clock, never wall time, never bare doubles.
// In real-time mode the clock is std::chrono::steady_clock. The lockstep simulator
// uses the same type with its own origin (t = 0 at scenario start), so algorithms
// never see the difference.
#include <chrono>
#include <cstdint>

namespace att::hal {

using Clock = std::chrono::steady_clock;
using Time = Clock::time_point;
using Duration = std::chrono::nanoseconds;

/// Seconds as double, for maths only (never for storage).
inline double to_seconds(Duration d) { return std::chrono::duration<double>(d).count(); }
inline double to_seconds(Time t) { return to_seconds(t.time_since_epoch()); }
inline Duration from_seconds(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}
inline Time time_from_seconds(double s) { return Time(from_seconds(s)); }

}  // namespace att::hal
