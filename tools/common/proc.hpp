#pragma once
// Per-thread CPU time of a running process from /proc, for the tools that measure the
// daemon's cost (bench_daemon_idle, bench_liveview).
#include <sys/types.h>

#include <map>
#include <string>

namespace att::tools {

struct ThreadTicks {
  std::string name;      ///< the kernel thread name (the daemon's thread-table row)
  long long ticks = 0;   ///< utime + stime, in clock ticks (sysconf(_SC_CLK_TCK))
};

/// Every thread of pid by thread id (/proc/<pid>/task/*/stat); empty if pid is gone.
std::map<int, ThreadTicks> thread_ticks(pid_t pid);

}  // namespace att::tools
