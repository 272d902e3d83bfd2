#pragma once
// The generic read loop of every device thread (lasers, odometry, cameras; the joints
// stage wraps it): read into a queue slot, publish, keep the counters and the health
// state machine ok -> degraded (stale) / failed -> ok, with one driver_fault /
// driver_recovered event per transition and a rate-limited log line.
#include <spdlog/spdlog.h>

#include <atomic>
#include <string>
#include <thread>

#include "daemon/log.hpp"
#include "daemon/output.hpp"
#include "daemon/stages/edges.hpp"
#include "daemon/threads.hpp"
#include "hal/device.hpp"

namespace att::daemon {

/// Live parameters of the driver threads (daemon.stale_after_ms,
/// daemon.fault_log_interval_ms); written under the settings mutex, read by every
/// driver thread.
struct DriverParams {
  std::atomic<int> stale_after_ms{500};
  std::atomic<int> fault_log_interval_ms{5000};
};

/// Everything the daemon knows about one device role, written by its driver thread.
struct DriverSlot {
  std::string role;
  std::string driver;
  hal::Device* dev = nullptr;
  EventOut* events = nullptr;  ///< driver_fault / driver_recovered
  std::atomic<std::uint64_t> samples{0}, errors{0}, timeouts{0};
  std::atomic<std::int64_t> last_stamp_ns{0}, last_rx_ns{0};
  std::atomic<double> rate_hz{0};
  std::atomic<int> state{static_cast<int>(hal::HealthState::kOk)};
  std::atomic<bool> ended{false};
  // watchdog-only
  std::uint64_t prev_samples = 0;
  hal::Time prev_t{};
};

inline constexpr auto kReadTimeout = std::chrono::milliseconds(100);
inline constexpr auto kErrorBackoff = std::chrono::milliseconds(100);

inline void emit_fault(DriverSlot& d, EventKind kind, const std::string& reason, hal::Time now) {
  Event e;
  e.kind = kind;
  e.stamp = now;
  e.name.set(d.role);
  e.detail.set(reason);
  if (d.events) d.events->publish(e);
}

/// Runs until stop or the end of the data. read(slot) -> hal::ReadStatus,
/// acquire() -> Sample& (the slot to read into), publish(slot) hands it on.
template <class Sample, class ReadFn, class AcquireFn, class PublishFn>
void driver_loop(DriverSlot& d, const DriverParams& params, const std::atomic<bool>& stop, LoopStats& ls, ReadFn read,
                 AcquireFn acquire, PublishFn publish) {
  RateLimit limit(std::chrono::milliseconds(params.fault_log_interval_ms.load()));
  hal::Time last_rx = hal::Clock::now();
  while (!stop.load(std::memory_order_relaxed)) {
    ls.beat(hal::Clock::now());
    Sample& slot = acquire();
    const hal::ReadStatus st = read(slot);
    const hal::Time now = hal::Clock::now();
    auto state = static_cast<hal::HealthState>(d.state.load(std::memory_order_relaxed));
    switch (st) {
      case hal::ReadStatus::kOk: {
        d.samples.fetch_add(1, std::memory_order_relaxed);
        d.last_stamp_ns.store(ns(slot.header.stamp), std::memory_order_relaxed);
        d.last_rx_ns.store(ns(now), std::memory_order_relaxed);
        last_rx = now;
        publish(slot);
        if (state != hal::HealthState::kOk) {
          d.state.store(static_cast<int>(hal::HealthState::kOk));
          emit_fault(d, EventKind::kDriverRecovered, "", now);
          spdlog::info("{}: recovered", d.role);
        }
        break;
      }
      case hal::ReadStatus::kTimeout: {
        d.timeouts.fetch_add(1, std::memory_order_relaxed);
        const auto stale = std::chrono::milliseconds(params.stale_after_ms.load(std::memory_order_relaxed));
        if (state == hal::HealthState::kOk && now - last_rx > stale) {
          d.state.store(static_cast<int>(hal::HealthState::kDegraded));
          const std::string why = "no data for " + std::to_string(stale.count()) + " ms";
          emit_fault(d, EventKind::kDriverFault, why, now);
          spdlog::warn("{}: {}", d.role, why);
        }
        break;
      }
      case hal::ReadStatus::kError: {
        d.errors.fetch_add(1, std::memory_order_relaxed);
        const std::string why = d.dev->health().reason;
        if (state != hal::HealthState::kFailed) {
          d.state.store(static_cast<int>(hal::HealthState::kFailed));
          emit_fault(d, EventKind::kDriverFault, why.empty() ? "read error" : why, now);
        }
        limit.set_interval(std::chrono::milliseconds(params.fault_log_interval_ms.load()));
        std::uint64_t suppressed = 0;
        if (limit.allow(now, &suppressed)) {
          spdlog::error("{}: read failed: {}{}", d.role, why,
                        suppressed ? fmt::format(" ({} similar suppressed)", suppressed) : std::string());
        }
        std::this_thread::sleep_until(now + kErrorBackoff);
        break;
      }
      case hal::ReadStatus::kEnd: {
        d.ended = true;
        emit_fault(d, EventKind::kDriverFault, "end of data", now);
        spdlog::info("{}: end of data", d.role);
        return;
      }
    }
    ls.loop_done(hal::Clock::now() - now);
  }
}

}  // namespace att::daemon
