#pragma once
// The generic read loop of every device thread (lasers, odometry, cameras; the joints
// stage wraps it): read into a queue slot, publish, keep the counters and the health
// state machine ok -> degraded (stale, or the device says so) / failed -> ok, with one
// driver_fault / driver_recovered event per transition (ok -> not ok, not ok -> ok), the
// time of the last transition, and a rate-limited log line.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <string>
#include <thread>

#include "daemon/log.hpp"
#include "daemon/output.hpp"
#include "daemon/stages/edges.hpp"
#include "daemon/threads.hpp"
#include "hal/device.hpp"

namespace att::daemon {

/// Live parameters of the driver threads (daemon.stale_after_ms, stale_after_periods,
/// fault_log_interval_ms); written under the settings mutex, read by every driver thread.
struct DriverParams {
  std::atomic<int> stale_after_ms{500};
  std::atomic<double> stale_after_periods{0};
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
  std::atomic<std::int64_t> since_ns{0};  ///< steady-clock time of the last state change (0 = none)
  std::atomic<bool> ended{false};
  // watchdog-only
  std::uint64_t prev_samples = 0;
  hal::Time prev_t{};
};

inline constexpr auto kReadTimeout = std::chrono::milliseconds(100);
inline constexpr auto kErrorBackoff = std::chrono::milliseconds(100);

inline void emit_fault(DriverSlot& d, EventKind kind, const std::string& reason, hal::Time now) {
  d.since_ns.store(ns(now), std::memory_order_relaxed);
  Event e;
  e.kind = kind;
  e.stamp = now;
  e.name.set(d.role);
  e.detail.set(reason);
  if (d.events) d.events->publish(e);
}

/// The sample period of a device: the median of the last kWindow intervals between the
/// stamps of its samples, 0 until kMinSamples were seen. The median, because samples come
/// in bursts when the reading thread or the device's process ran late (a loaded machine:
/// four scans read within a millisecond, then 100 ms of nothing) and leave gaps when the
/// device has a fault; a mean that left gaps out and kept the bursts ratcheted down to a
/// few milliseconds under load, and the laser then flapped "no data for 5 ms" for good.
/// The sensor's stamps rather than the arrival times: they keep its period through a burst.
struct PeriodEstimate {
  static constexpr int kWindow = 31;
  static constexpr int kMinSamples = 20;
  void add(double dt) {
    if (!(dt > 0)) return;  // a clock that jumped back, a repeated stamp
    ring_[static_cast<std::size_t>(next_)] = dt;
    next_ = (next_ + 1) % kWindow;
    n_ = std::min(n_ + 1, kWindow);
    if (n_ < kMinSamples) return;
    std::array<double, kWindow> v{};
    std::copy_n(ring_.begin(), n_, v.begin());
    auto mid = v.begin() + n_ / 2;
    std::nth_element(v.begin(), mid, v.begin() + n_);
    period_s_ = *mid;
  }
  double known() const { return period_s_; }

 private:
  std::array<double, kWindow> ring_{};
  int next_ = 0, n_ = 0;
  double period_s_ = 0;
};

/// No sample for this long = stale: daemon.stale_after_ms, or stale_after_periods of the
/// measured period if that is shorter (never below 5 ms).
inline hal::Duration stale_threshold(const DriverParams& p, const PeriodEstimate& pe) {
  hal::Duration t = std::chrono::milliseconds(p.stale_after_ms.load(std::memory_order_relaxed));
  const double k = p.stale_after_periods.load(std::memory_order_relaxed);
  if (k > 0 && pe.known() > 0) {
    const auto by_period = std::chrono::duration_cast<hal::Duration>(std::chrono::duration<double>(k * pe.known()));
    t = std::max<hal::Duration>(std::min(t, by_period), std::chrono::milliseconds(5));
  }
  return t;
}

/// Runs until stop or the end of the data. read(slot, timeout) -> hal::ReadStatus,
/// acquire() -> Sample& (the slot to read into), publish(slot) hands it on. The read
/// timeout is a third of the stale threshold (at most kReadTimeout), so staleness is
/// noticed within a third of the threshold. stale_by_period = false: only stale_after_ms
/// (the joints: the CAN master supervises its drives itself).
template <class Sample, class ReadFn, class AcquireFn, class PublishFn>
void driver_loop(DriverSlot& d, const DriverParams& params, const std::atomic<bool>& stop, LoopStats& ls, ReadFn read,
                 AcquireFn acquire, PublishFn publish, bool stale_by_period = true) {
  RateLimit limit(std::chrono::milliseconds(params.fault_log_interval_ms.load()));
  hal::Time last_rx = hal::Clock::now();
  hal::Time last_stamp{};
  PeriodEstimate period;
  bool have_rx = false, dev_ok_seen = false;
  while (!stop.load(std::memory_order_relaxed)) {
    ls.beat(hal::Clock::now());
    Sample& slot = acquire();
    const hal::Duration stale = stale_threshold(params, stale_by_period ? period : PeriodEstimate{});
    hal::ReadStatus st = read(slot, std::clamp<hal::Duration>(stale / 3, std::chrono::milliseconds(2), kReadTimeout));
    hal::Time now = hal::Clock::now();
    auto state = static_cast<hal::HealthState>(d.state.load(std::memory_order_relaxed));
    if (st == hal::ReadStatus::kTimeout && state == hal::HealthState::kOk && now - last_rx > stale) {
      // Before calling it stale, one more read without waiting: a sample that is there by
      // now was late because this thread ran late (a loaded machine), not the device.
      st = read(slot, hal::Duration::zero());
      now = hal::Clock::now();
    }
    switch (st) {
      case hal::ReadStatus::kOk: {
        d.samples.fetch_add(1, std::memory_order_relaxed);
        d.last_stamp_ns.store(ns(slot.header.stamp), std::memory_order_relaxed);
        d.last_rx_ns.store(ns(now), std::memory_order_relaxed);
        if (have_rx) period.add(hal::to_seconds(slot.header.stamp - last_stamp));
        have_rx = true;
        last_stamp = slot.header.stamp;
        last_rx = now;
        publish(slot);
        // the device's own view counts too (a driver that drops bad scans, a CAN master
        // holding a lost drive, a sensor clock that jumped): data flows, yet it is not ok.
        // Only once the device has been ok (a CAN head "starting" until it is homed is no
        // fault; status shows it). The health copy allocates only while there is a reason.
        const hal::Health h = d.dev->health();
        if (h.state == hal::HealthState::kOk) dev_ok_seen = true;
        if (!dev_ok_seen) break;
        if (state == hal::HealthState::kOk && h.state != hal::HealthState::kOk) {
          d.state.store(static_cast<int>(h.state));
          emit_fault(d, EventKind::kDriverFault, h.reason.empty() ? "device reports a fault" : h.reason, now);
          spdlog::warn("{}: {}", d.role, h.reason);
        } else if (state != hal::HealthState::kOk && h.state == hal::HealthState::kOk) {
          d.state.store(static_cast<int>(hal::HealthState::kOk));
          emit_fault(d, EventKind::kDriverRecovered, "", now);
          spdlog::info("{}: recovered", d.role);
        } else if (state != hal::HealthState::kOk && h.state != state) {
          d.state.store(static_cast<int>(h.state));  // degraded <-> failed: no new event
        }
        break;
      }
      case hal::ReadStatus::kTimeout: {
        d.timeouts.fetch_add(1, std::memory_order_relaxed);
        if (state == hal::HealthState::kOk && dev_ok_seen) {
          // no sample, but the device may say why (a SCIP laser dropping garbled scans):
          // reported now, not a stale threshold later
          const hal::Health h = d.dev->health();
          if (h.state != hal::HealthState::kOk) {
            d.state.store(static_cast<int>(h.state));
            emit_fault(d, EventKind::kDriverFault, h.reason.empty() ? "device reports a fault" : h.reason, now);
            spdlog::warn("{}: {}", d.role, h.reason);
            break;
          }
        }
        if (state == hal::HealthState::kOk && now - last_rx > stale) {
          d.state.store(static_cast<int>(hal::HealthState::kDegraded));
          const std::string why =
              "no data for " + std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(stale).count()) + " ms";
          emit_fault(d, EventKind::kDriverFault, why, now);
          std::uint64_t suppressed = 0;
          if (limit.allow(now, &suppressed)) spdlog::warn("{}: {}", d.role, why);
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
