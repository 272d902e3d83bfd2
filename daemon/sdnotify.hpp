#pragma once
// The two small systemd protocols the daemon speaks itself (no libsystemd):
//  * sd_notify: datagrams "READY=1", "WATCHDOG=1", "STATUS=...", "STOPPING=1" to the
//    AF_UNIX socket named by $NOTIFY_SOCKET (a path, or '@' for the abstract namespace).
//    Without NOTIFY_SOCKET every call is a no-op returning false.
//  * socket activation: $LISTEN_PID == getpid() and $LISTEN_FDS = n give fds 3..3+n-1.
//  * watchdog: $WATCHDOG_USEC (and WATCHDOG_PID) give the period systemd expects.
// Thread safety: Notifier::send may be called from any thread (one sendto per call).
#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace att::daemon {

class Notifier {
 public:
  /// Reads NOTIFY_SOCKET from the environment (and unsets nothing).
  Notifier();
  ~Notifier();
  Notifier(const Notifier&) = delete;
  Notifier& operator=(const Notifier&) = delete;
  bool enabled() const { return fd_ >= 0; }
  /// Sends one datagram (newline-separated assignments). False if disabled or failed.
  bool send(const std::string& state) const;
  bool ready() const { return send("READY=1"); }
  bool watchdog() const { return send("WATCHDOG=1"); }
  bool status(const std::string& s) const { return send("STATUS=" + s); }
  bool stopping() const { return send("STOPPING=1"); }

 private:
  int fd_ = -1;
  std::string path_;  // with a leading '\0' for the abstract namespace
};

/// systemd's watchdog period for this process, if WATCHDOG_USEC is set (and
/// WATCHDOG_PID is unset or ours).
std::optional<std::chrono::microseconds> watchdog_period();

/// File descriptors passed by socket activation (empty if none or not for us). Marks
/// them close-on-exec. unset_env removes LISTEN_* so children do not inherit them.
std::vector<int> listen_fds(bool unset_env = true);

}  // namespace att::daemon
