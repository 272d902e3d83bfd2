#pragma once
// Watchdog stage: per-driver sample rates, liveness of the real-time loops
// (WATCHDOG=1 only while every heartbeat is younger than daemon.stall_timeout_ms),
// STATUS= lines, and the end of the run (--duration, the scenario's end: a
// scenario_end event, and with --once finished()).
//
// Reads:  every thread's LoopStats, every driver slot's sample counter.
// Writes: the driver slots' rate_hz, the lifecycle events, `finished`.
// Thread: "watchdog" (SCHED_OTHER, daemon.watchdog_period_ms, at most half the systemd
// watchdog period).
#include <atomic>
#include <functional>
#include <list>
#include <string>

#include "daemon/output.hpp"
#include "daemon/sdnotify.hpp"
#include "daemon/stages/driver.hpp"
#include "daemon/threads.hpp"

namespace att::daemon {

class WatchdogStage {
 public:
  struct Edges {
    Doorbell& wake;  ///< rung at stop
    std::list<DriverSlot>& drivers;
    const std::list<TableThread>& threads;
    Notifier& notifier;
    std::function<std::string()> status_line;  ///< STATUS= text
    EventOut& events;                          ///< writes (scenario_end)
    std::atomic<bool>& finished;               ///< writes
  };
  struct Config {
    std::chrono::milliseconds period{500};
    std::chrono::milliseconds stall_timeout{2000};
    hal::Time started_at{};
    double duration_s = 0;            ///< --duration (0 = none)
    hal::Time scenario_end{};         ///< the simulated scenario's end (epoch = none)
    std::string scenario_name;
    bool exit_at_scenario_end = false;  ///< --once
  };
  WatchdogStage(Edges edges, Config config) : e_(std::move(edges)), c_(std::move(config)) {}
  void run(const std::atomic<bool>& stop, LoopStats& ls);

 private:
  Edges e_;
  Config c_;
  bool scenario_end_sent_ = false;
};

}  // namespace att::daemon
