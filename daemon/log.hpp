#pragma once
// Logging: one asynchronous spdlog logger ("attentiond"). Real-time threads only
// format into the async queue (overrun policy: overrun_oldest, never block); the
// writing thread does the I/O on stderr. When JOURNAL_STREAM is set (run by systemd)
// lines carry sd-daemon "<N>" priority prefixes and no timestamps (the journal adds
// them); otherwise a timestamped human format.
#include <spdlog/spdlog.h>

#include <chrono>
#include <string>

#include "hal/time.hpp"

namespace att::daemon {

/// Creates and installs the async logger as spdlog's default. Idempotent.
void init_logging(const std::string& level, bool force_journal = false);
/// Flushes and stops the logger thread (at exit).
void shutdown_logging();
/// true if stderr goes to the journal (JOURNAL_STREAM matches stderr's device/inode).
bool stderr_is_journal();

/// Rate limiter for repeated faults; one per fault site, used by one thread.
/// allow() returns true at most once per interval and reports how many were
/// suppressed since the last allowed message.
class RateLimit {
 public:
  explicit RateLimit(std::chrono::milliseconds interval = std::chrono::seconds(5)) : interval_(interval) {}
  void set_interval(std::chrono::milliseconds i) { interval_ = i; }
  bool allow(hal::Time now, std::uint64_t* suppressed = nullptr) {
    if (last_ != hal::Time{} && now - last_ < interval_) {
      ++suppressed_;
      return false;
    }
    if (suppressed) *suppressed = suppressed_;
    suppressed_ = 0;
    last_ = now;
    return true;
  }

 private:
  std::chrono::milliseconds interval_;
  hal::Time last_{};
  std::uint64_t suppressed_ = 0;
};

}  // namespace att::daemon
