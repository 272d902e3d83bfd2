#pragma once
// One interface per device class. Drivers are passive objects: the daemon owns the
// thread that calls read() in a loop (pull model), so timeouts, counters and health
// live once in the daemon, above the backends.
//
// Lifecycle:  constructed --configure()--> configured --start()--> running
//             running --stop()--> configured;  any --fault--> health() == kFailed
// configure/start/stop are called from one thread; read() only from the driver's
// thread while running; health() from any thread (implementations make it safe).
#include <memory>
#include <mutex>
#include <string>

#include "hal/types.hpp"

namespace att::hal {

enum class HealthState { kOk, kDegraded, kFailed };

struct Health {
  HealthState state = HealthState::kOk;
  std::string reason;  ///< empty when ok
};

inline const char* to_string(HealthState s) {
  switch (s) {
    case HealthState::kOk: return "ok";
    case HealthState::kDegraded: return "degraded";
    case HealthState::kFailed: return "failed";
  }
  return "?";
}

/// Result of a blocking read.
enum class ReadStatus {
  kOk,       ///< out was filled with a new sample
  kTimeout,  ///< no sample within the timeout; not an error by itself
  kError,    ///< device fault; health() says why; the caller may retry later
  kEnd,      ///< a replay reached its end; no more samples will come
};

/// Counters every driver keeps (read by the daemon for `status`).
struct DriverCounters {
  std::uint64_t samples = 0;
  std::uint64_t errors = 0;      ///< malformed/truncated/checksum etc.
  std::uint64_t reconnects = 0;
};

class Device {
 public:
  virtual ~Device() = default;
  /// Throws std::runtime_error with a clear message if the device cannot be set up.
  virtual void configure() {}
  virtual void start() = 0;
  /// Must make a blocked read() return within ~100 ms.
  virtual void stop() = 0;
  virtual Health health() const = 0;
  virtual DriverCounters counters() const { return {}; }
  /// Driver name as in the registry ("sim", "hokuyo", ...).
  virtual std::string driver_name() const = 0;
  /// Ends a state the driver does not leave by itself (a CAN drive parked in fault):
  /// how many parts were in it; -1 if the driver has nothing to re-arm.
  virtual int rearm() { return -1; }
};

class LaserScanner : public Device {
 public:
  virtual ReadStatus read(LaserScan& out, Duration timeout) = 0;
};

class TofCamera : public Device {
 public:
  virtual ReadStatus read(TofFrame& out, Duration timeout) = 0;
};

class ColourCamera : public Device {
 public:
  virtual ReadStatus read(ColourImage& out, Duration timeout) = 0;
};

class OdometrySource : public Device {
 public:
  virtual ReadStatus read(Odometry& out, Duration timeout) = 0;
};

/// The head actuators (torso yaw, neck pan, neck tilt). Limits and hold on
/// communication loss are enforced inside the implementation, whatever is commanded.
class JointBus : public Device {
 public:
  /// Non-blocking: latest command wins.
  virtual void command(const JointCommand& cmd) = 0;
  /// Blocks until a new joint state (or timeout). Called from the actuator thread.
  virtual ReadStatus read(JointStates& out, Duration timeout) = 0;
};

/// Thread-safe health holder for driver implementations.
class HealthCell {
 public:
  void set(HealthState s, std::string reason = {}) {
    std::lock_guard<std::mutex> l(m_);
    h_.state = s;
    h_.reason = std::move(reason);
  }
  Health get() const {
    std::lock_guard<std::mutex> l(m_);
    return h_;
  }

 private:
  mutable std::mutex m_;
  Health h_;
};

}  // namespace att::hal
