#pragma once
// Real-time simulated devices (the daemon's fake-hardware mode): hal::LaserScanner,
// hal::TofCamera, hal::ColourCamera and hal::OdometrySource over a shared const World,
// paced by the wall clock.
//
// Timing: sample k of a device shows simulated time phase_s + k / rate_hz; its stamp is
// world.stamp_at(that) (so call World::set_t0(hal::Clock::now()) before sharing the
// world). read() blocks until the next sample's time (plus the injected lateness),
// returns kTimeout if that is beyond the timeout, and returns kTimeout within ~1 ms
// after stop(). A slow consumer gets the newest sample (older ones are dropped and
// counted; seq = k, so gaps are visible). Images are rendered with the head joints at
// the image's own timestamp (HeadJointsAt, e.g. from hal::JointHistory::at).
//
// Failure injection (STYLE.md practice 5), from the `failure` map of the params:
//   mode: none | off | stuck | garbage | truncated | late | intermittent
//   off:          no samples (read times out), like an unplugged device
//   stuck:        the payload freezes at the first sample of the failure; headers advance
//   garbage:      structurally valid samples with random content (probability)
//   truncated:    read returns kError, counters().errors++, health degraded (probability)
//   late:         samples arrive late_s after their stamp
//   intermittent: cycles of period_s, the first off_fraction of each without samples
// active from start_s (simulated seconds) for duration_s (0 = forever). Random choices
// are seeded by (scenario seed, device, k): reproducible.
//
// Thread safety: read() from one thread; start/stop/configure from one (other) thread;
// health()/counters() from any. The World is shared read-only between devices.
#include <array>
#include <functional>
#include <memory>

#include "config/src/reader.hpp"
#include "drivers/sim/world.hpp"
#include "hal/device.hpp"

namespace att::sim {

struct FailureSpec {
  enum class Mode { kNone, kOff, kStuck, kGarbage, kTruncated, kLate, kIntermittent };
  Mode mode = Mode::kNone;
  double start_s = 0.0;      ///< simulated time the failure begins
  double duration_s = 0.0;   ///< 0 = until the end
  double late_s = 0.2;       ///< late: delivery delay after the stamp
  double period_s = 2.0;     ///< intermittent: cycle length
  double off_fraction = 0.5; ///< intermittent: share of each cycle without samples
  double probability = 1.0;  ///< garbage/truncated: share of samples affected
  /// True if the failure applies at simulated time s.
  bool active(double s) const;
};

/// Reads a `failure` map (keys above). Unknown keys are errors.
FailureSpec read_failure(config::Reader& r);

/// Head joint positions (torso yaw, neck pan, neck tilt; rad) at a timestamp.
using HeadJointsAt = std::function<std::array<double, hal::kJointCount>(hal::Time)>;

/// params keys: phase_s (offset of the sample grid, s), failure (map). The rate is the
/// World's sensor profile's. which: 0 = low laser (legs), 1 = high laser (torsos).
/// Driver name "sim". Throws config::ConfigError for bad params.
std::unique_ptr<hal::LaserScanner> make_sim_laser(std::shared_ptr<const World> world, int which,
                                                  config::Reader& params);
/// head_at may be empty (head at zero). params: phase_s, failure.
std::unique_ptr<hal::TofCamera> make_sim_tof(std::shared_ptr<const World> world, HeadJointsAt head_at,
                                             config::Reader& params);
std::unique_ptr<hal::ColourCamera> make_sim_colour(std::shared_ptr<const World> world, HeadJointsAt head_at,
                                                   config::Reader& params);
/// params: rate_hz (default 50), phase_s, failure.
std::unique_ptr<hal::OdometrySource> make_sim_odometry(std::shared_ptr<const World> world,
                                                       config::Reader& params);

/// Sensor profile bindings (keys = the field names, e.g. fov_deg, noise_sd_m). For the
/// ToF camera `model: sr4000 | modern` picks the defaults the other keys override.
void read(config::Reader& r, LaserProfile& p);
void read(config::Reader& r, TofProfile& p);
void read(config::Reader& r, ColourProfile& p);
/// Map with children laser_low, laser_high, tof, colour.
SensorProfiles read_sensor_profiles(config::Reader& r);

}  // namespace att::sim
