#include "daemon/stages/watchdog.hpp"

#include <spdlog/spdlog.h>

namespace att::daemon {

void WatchdogStage::run(const std::atomic<bool>& stop, LoopStats& ls) {
  auto sd_period = watchdog_period();
  auto wd_interval = sd_period ? std::min<hal::Duration>(c_.period, *sd_period / 2) : hal::Duration(c_.period);
  hal::Time next = hal::Clock::now() + wd_interval;
  hal::Time last_status{};
  bool stalled_logged = false;
  while (!stop.load(std::memory_order_relaxed)) {
    const hal::Time now = hal::Clock::now();
    ls.beat(now);
    // rates
    for (auto& d : e_.drivers) {
      const std::uint64_t n = d.samples.load(std::memory_order_relaxed);
      if (d.prev_t != hal::Time{}) {
        const double dt = hal::to_seconds(now - d.prev_t);
        if (dt > 0) d.rate_hz = static_cast<double>(n - d.prev_samples) / dt;
      }
      d.prev_samples = n;
      d.prev_t = now;
    }
    // liveness of the real-time loops
    std::string stalled;
    for (const auto& t : e_.threads) {
      if (!t.spec().realtime_loop || !t.stats().running.load()) continue;
      const hal::Time hb{hal::Duration(t.stats().heartbeat_ns.load(std::memory_order_relaxed))};
      if (now - hb > c_.stall_timeout) stalled += (stalled.empty() ? "" : ",") + std::string(t.spec().name);
    }
    if (stalled.empty()) {
      e_.notifier.watchdog();
      stalled_logged = false;
    } else if (!stalled_logged) {
      spdlog::error("watchdog: real-time loop(s) stalled: {}; withholding WATCHDOG=1", stalled);
      e_.notifier.status("stalled: " + stalled);
      stalled_logged = true;
    }
    if (now - last_status > std::chrono::seconds(5)) {
      last_status = now;
      e_.notifier.status(e_.status_line());
    }
    // end of run
    if (c_.duration_s > 0 && now - c_.started_at > hal::from_seconds(c_.duration_s)) e_.finished = true;
    if (c_.scenario_end != hal::Time{} && now > c_.scenario_end && !scenario_end_sent_) {
      scenario_end_sent_ = true;
      Event e;
      e.kind = EventKind::kScenarioEnd;
      e.stamp = now;
      e.name.set(c_.scenario_name);
      e_.events.publish(e);
      if (c_.exit_at_scenario_end) e_.finished = true;
    }
    const hal::Time end = hal::Clock::now();
    ls.loop_done(end - now);
    if (end > next) {
      ls.overruns.fetch_add(1, std::memory_order_relaxed);
      next = end + wd_interval;
    } else {
      e_.wake.wait(next - end);  // rung at stop
      next += wd_interval;
    }
  }
}

}  // namespace att::daemon
