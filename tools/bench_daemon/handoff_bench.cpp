// Queue hand-off latency driver thread -> consumer thread through the daemon's
// SampleQueue + Doorbell (the laser -> tracker edge), with a full 1081-beam scan per
// sample. Background load: attentiond --fake on the empty scenario, started by the
// benchmark (set ATT_BENCH_NO_DAEMON=1 to skip). Reports median and p99 in us.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <thread>
#include <vector>

#include "daemon/queue.hpp"
#include "hal/types.hpp"

using namespace att;

namespace {

pid_t start_daemon() {
  if (std::getenv("ATT_BENCH_NO_DAEMON")) return -1;
#ifdef ATTENTIOND_BIN
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string sock = "/tmp/att-bench-" + std::to_string(getpid()) + ".sock";
    execl(ATTENTIOND_BIN, ATTENTIOND_BIN, "--fake", "--quiet", "--log-level", "error", "--scenario",
          "config/scenarios/empty_room.yaml", "--socket", sock.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  return pid;
#else
  return -1;
#endif
}

void BM_LaserHandoff(benchmark::State& state) {
  const pid_t daemon = start_daemon();
  daemon::Doorbell bell;
  daemon::SampleQueue<hal::LaserScan> q("bench", 4, daemon::OverflowPolicy::kDropNewest,
                                        [](hal::LaserScan& s) { s.ranges_m.reserve(2048); }, &bell);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> received{0};
  std::vector<double> lat_us;
  lat_us.reserve(1 << 20);
  std::thread consumer([&] {
    while (!stop.load()) {
      bell.wait(std::chrono::milliseconds(20));
      while (hal::LaserScan* s = q.pop()) {
        const auto now = hal::Clock::now();
        lat_us.push_back(std::chrono::duration<double, std::micro>(now - q.published_at()).count());
        benchmark::DoNotOptimize(s->ranges_m.data());
        q.release();
        received.fetch_add(1);
      }
    }
  });
  std::uint64_t seq = 0;
  for (auto _ : state) {
    hal::LaserScan& s = q.acquire();
    s.header.seq = seq++;
    s.ranges_m.assign(1081, 2.0f);
    q.publish();
    // a driver produces at its sensor rate; 1 ms keeps the consumer idle in between
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  stop = true;
  consumer.join();
  if (daemon > 0) {
    kill(daemon, SIGTERM);
    waitpid(daemon, nullptr, 0);
  }
  std::sort(lat_us.begin(), lat_us.end());
  if (!lat_us.empty()) {
    state.counters["median_us"] = lat_us[lat_us.size() / 2];
    state.counters["p99_us"] = lat_us[std::min(lat_us.size() - 1, lat_us.size() * 99 / 100)];
    state.counters["max_us"] = lat_us.back();
  }
  state.counters["dropped"] = static_cast<double>(q.counters().dropped);
  state.counters["daemon_running"] = daemon > 0 ? 1 : 0;
}
BENCHMARK(BM_LaserHandoff)->Iterations(3000)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
