// bench_daemon_idle: starts `attentiond --fake --scenario config/scenarios/empty_room.yaml`,
// lets it settle, then measures per-thread CPU time (/proc/<pid>/task/*/stat utime+stime)
// over a window and the resident memory (VmRSS). Prints a per-thread table and JSON
// totals on stdout: all threads, and all but the simulator's (the sensor driver threads
// render the simulated world inside read(); the canopen-sim drive threads simulate the
// motors).
//   bench_daemon_idle [--seconds N] [--scenario FILE]
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>

#include "tools/common/proc.hpp"

namespace {

long rss_kb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20;
  std::string scenario = std::string(ATT_SOURCE_ROOT) + "/config/scenarios/empty_room.yaml";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::printf("usage: bench_daemon_idle [--seconds N] [--scenario FILE]\n");
      return 0;
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (a == "--scenario" && i + 1 < argc) {
      scenario = argv[++i];
    } else {
      std::fprintf(stderr, "bench_daemon_idle: error: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  const std::string sock = "/tmp/att-idle-" + std::to_string(getpid()) + ".sock";
  const pid_t pid = fork();
  if (pid == 0) {
    execl(ATTENTIOND_BIN, ATTENTIOND_BIN, "--fake", "--quiet", "--log-level", "error", "--scenario", scenario.c_str(),
          "--socket", sock.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const auto a = att::tools::thread_ticks(pid);
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const auto b = att::tools::thread_ticks(pid);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long rss = rss_kb(pid);
  kill(pid, SIGTERM);
  waitpid(pid, nullptr, 0);
  const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
  const std::set<std::string> sim = {"laser_low", "laser_high", "tof", "colour", "odometry"};
  std::map<std::string, double> by_name;
  for (const auto& [tid, v] : b) {
    const auto it = a.find(tid);
    const long long d = v.ticks - (it == a.end() ? 0 : it->second.ticks);
    by_name[v.name] += 100.0 * static_cast<double>(d) / hz / wall;
  }
  double total = 0, non_sim = 0;
  std::fprintf(stderr, "%-16s %8s\n", "THREAD", "CPU_%");
  for (const auto& [n, pct] : by_name) {
    std::fprintf(stderr, "%-16s %8.2f%s\n", n.c_str(), pct, sim.count(n) || n.rfind("cia402-sim", 0) == 0 ? "  (sim)" : "");
    total += pct;
    if (!sim.count(n) && n.rfind("cia402-sim", 0) != 0) non_sim += pct;
  }
  std::printf("{\"window_s\": %.1f, \"cpu_percent_all\": %.2f, \"cpu_percent_without_sim\": %.2f, \"rss_mb\": %.1f}\n",
              wall, total, non_sim, static_cast<double>(rss) / 1024.0);
  return 0;
}
