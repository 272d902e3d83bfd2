#pragma once
// The daemon's thread table and the loop runner every thread uses.
//
// kThreadTable lists every thread the daemon starts: name (also the kernel thread name
// and the `daemon.threads` config key), scheduling policy, SCHED_FIFO priority, CPU
// (-1 = any), and period (0 = event driven: the loop blocks in a driver read or on a
// doorbell). docs/architecture.md reproduces this table.
//
// realtime: enforce -> mlockall(MCL_CURRENT|MCL_FUTURE) and SCHED_FIFO per the table; a
// failure throws (the start stops). warn -> the same attempts; failures are logged once
// and the thread runs SCHED_OTHER. off -> nothing is attempted.
//
// LoopStats: per-thread heartbeat, loop count, last/max loop time and overruns (a
// periodic loop that finished after its next deadline). Written by the owning thread,
// read by the watchdog and `status` (relaxed atomics).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "config/bind/daemon.hpp"
#include "hal/time.hpp"

namespace att::daemon {

enum class SchedPolicy { kFifo, kOther };

struct ThreadSpec {
  std::string_view name;
  SchedPolicy policy;
  int priority;  ///< SCHED_FIFO priority (ignored for kOther)
  int cpu;       ///< -1 = any
  std::chrono::milliseconds period;  ///< 0 = event driven
  bool realtime_loop;  ///< checked by the watchdog (a stall withholds WATCHDOG=1)
};

/// Every thread of the daemon. Priorities: actuators above lasers above cameras above
/// the consumers; the server and watchdog run SCHED_OTHER (never on a real-time path).
inline constexpr ThreadSpec kThreadTable[] = {
    {"joints", SchedPolicy::kFifo, 85, -1, std::chrono::milliseconds(10), true},
    {"laser_low", SchedPolicy::kFifo, 80, -1, std::chrono::milliseconds(0), true},
    {"laser_high", SchedPolicy::kFifo, 80, -1, std::chrono::milliseconds(0), true},
    {"odometry", SchedPolicy::kFifo, 78, -1, std::chrono::milliseconds(0), true},
    {"tracker", SchedPolicy::kFifo, 75, -1, std::chrono::milliseconds(0), true},
    {"gaze", SchedPolicy::kFifo, 70, -1, std::chrono::milliseconds(20), true},
    {"tof", SchedPolicy::kFifo, 65, -1, std::chrono::milliseconds(0), true},
    {"colour", SchedPolicy::kFifo, 60, -1, std::chrono::milliseconds(0), true},
    {"gesture", SchedPolicy::kFifo, 55, -1, std::chrono::milliseconds(0), true},
    {"vision", SchedPolicy::kOther, 0, -1, std::chrono::milliseconds(0), false},
    {"server", SchedPolicy::kOther, 0, -1, std::chrono::milliseconds(0), false},
    {"watchdog", SchedPolicy::kOther, 0, -1, std::chrono::milliseconds(500), false},
    // the output stream's sinks (daemon/sinks/): event driven, never real-time
    {"record", SchedPolicy::kOther, 0, -1, std::chrono::milliseconds(0), false},
    {"foxglove", SchedPolicy::kOther, 0, -1, std::chrono::milliseconds(0), false},
    {"ros2", SchedPolicy::kOther, 0, -1, std::chrono::milliseconds(0), false},
};

/// Table entry by name (throws std::out_of_range for an unknown name).
const ThreadSpec& thread_spec(std::string_view name);

struct LoopStats {
  std::atomic<std::int64_t> heartbeat_ns{0};  ///< steady clock at the last loop start
  std::atomic<std::uint64_t> loops{0};
  std::atomic<std::uint64_t> overruns{0};
  std::atomic<std::int64_t> last_loop_ns{0};
  std::atomic<std::int64_t> max_loop_ns{0};
  std::atomic<bool> realtime{false};  ///< SCHED_FIFO actually in effect
  std::atomic<bool> running{false};

  void beat(hal::Time now) { heartbeat_ns.store(now.time_since_epoch().count(), std::memory_order_relaxed); }
  void loop_done(hal::Duration took) {
    loops.fetch_add(1, std::memory_order_relaxed);
    last_loop_ns.store(took.count(), std::memory_order_relaxed);
    if (took.count() > max_loop_ns.load(std::memory_order_relaxed)) max_loop_ns.store(took.count(), std::memory_order_relaxed);
  }
};

/// mlockall(MCL_CURRENT | MCL_FUTURE) under kEnforce only, throwing std::runtime_error
/// if it is refused; kWarn and kOff do not lock memory. Returns "".
std::string lock_memory(config::RealtimeMode mode);

/// Applies name, policy/priority and CPU affinity to the calling thread. Returns "" or
/// the reason the real-time settings could not be applied (kWarn); throws under kEnforce.
std::string apply_to_current_thread(const ThreadSpec& spec, config::RealtimeMode mode, bool* realtime_ok);

/// A running thread of the table: applies the spec, then calls body(stats) which loops
/// until stop is requested. join() in the destructor.
class TableThread {
 public:
  TableThread() = default;
  TableThread(const ThreadSpec& spec, config::RealtimeMode mode, const config::ThreadOverride* ov,
              std::function<void(LoopStats&)> body, std::function<void(const std::string&)> warn);
  ~TableThread();
  TableThread(TableThread&&) = delete;
  void join();
  const ThreadSpec& spec() const { return spec_; }
  LoopStats& stats() { return stats_; }
  const LoopStats& stats() const { return stats_; }

 private:
  ThreadSpec spec_{};
  LoopStats stats_;
  std::thread thread_;
};

/// Deadline-based periodic loop helper: sleep_until the next deadline; counts an
/// overrun (and re-anchors) when the deadline has already passed.
class PeriodicTimer {
 public:
  explicit PeriodicTimer(hal::Duration period) : period_(period), next_(hal::Clock::now() + period) {}
  /// Sleeps until the next deadline; returns false if the previous loop overran.
  bool wait(LoopStats& stats);

 private:
  hal::Duration period_;
  hal::Time next_;
};

}  // namespace att::daemon
