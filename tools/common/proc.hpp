#pragma once
// The daemon as a child process, for the tools that measure it (bench_daemon_idle,
// bench_liveview, bench_record_daemon): per-thread CPU time from /proc, start and stop,
// one request on its command socket.
#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace att::tools {

struct ThreadTicks {
  std::string name;      ///< the kernel thread name (the daemon's thread-table row)
  long long ticks = 0;   ///< utime + stime, in clock ticks (sysconf(_SC_CLK_TCK))
  long long cpu_ns = 0;  ///< time on a CPU in ns (schedstat's first field): finer than ticks
};

/// Every thread of pid by thread id (/proc/<pid>/task/*/stat); empty if pid is gone.
std::map<int, ThreadTicks> thread_ticks(pid_t pid);

/// Runs args[0] with args, its stdout on /dev/null (the daemon's console lines are not the
/// tool's output), at SCHED_FIFO fifo_priority if > 0. -1 if fork failed.
pid_t spawn_quiet(const std::vector<std::string>& args, int fifo_priority = 0);

/// SIGTERM, then SIGKILL if pid has not exited within grace; reaps it.
void stop_process(pid_t pid, std::chrono::milliseconds grace);

/// One request line on the Unix socket at path, retried every 100 ms (while the daemon
/// starts) up to attempts times: the answer (the first line with an "id"), or nullopt with
/// why set. If watch > 0 and that process has exited, gives up at once.
std::optional<nlohmann::json> socket_request(const std::string& path, const std::string& line, int attempts,
                                             pid_t watch, std::string& why);

}  // namespace att::tools
