// Queue hand-off latency driver thread -> consumer thread through the daemon's
// SampleQueue (the laser -> tracker edge), with a full 1081-beam scan per sample.
// Background load: attentiond --fake on the empty scenario, started by the benchmark
// (set ATT_BENCH_NO_DAEMON=1 to skip). Reports median, p99 and max in us.
//
// Arguments (benchmark name /SCHED/WAKE):
//   SCHED 0: producer and consumer at SCHED_OTHER (a development machine, realtime: warn
//            refused or off); 1: at the thread table's SCHED_FIFO priorities (laser_low 80
//            -> tracker 75) through daemon::apply_to_current_thread(enforce) — the
//            counter `fifo` says whether both threads really got SCHED_FIFO; 2: the same
//            with both threads pinned to CPU 1 (the woken consumer then runs when the
//            producer sleeps instead of being pushed to the other, busy CPU by an IPI).
//   WAKE  0: the daemon's Doorbell (eventfd write + poll); 1: a futex word
//            (FUTEX_WAKE / FUTEX_WAIT with timeout), for comparison.
// Every page the hand-off touches is pre-faulted (slots resized to their maximum at
// construction, the latency array written before the run), and the consumer's wait
// timeout is the tracker's (50 ms): it only bounds the wait, a ring wakes it at once.
#include <benchmark/benchmark.h>
#include <linux/futex.h>
#include <sched.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <climits>
#include <cstdlib>
#include <thread>
#include <vector>

#include "daemon/queue.hpp"
#include "daemon/threads.hpp"
#include "hal/types.hpp"

using namespace att;

namespace {

constexpr auto kConsumerTimeout = std::chrono::milliseconds(50);  // tracker_loop's wait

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

/// Futex doorbell: ring = increment + FUTEX_WAKE; wait = FUTEX_WAIT on the last seen value.
class FutexBell {
 public:
  void ring() {
    word_.fetch_add(1, std::memory_order_release);
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word_), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
  }
  bool wait(hal::Duration timeout) {
    const std::uint32_t now = word_.load(std::memory_order_acquire);
    if (now != seen_) {
      seen_ = now;
      return true;
    }
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    timespec ts{static_cast<time_t>(s.count()), static_cast<long>((timeout - s).count())};
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word_), FUTEX_WAIT_PRIVATE, seen_, &ts, nullptr, 0);
    seen_ = word_.load(std::memory_order_acquire);
    return true;
  }

 private:
  std::atomic<std::uint32_t> word_{0};
  std::uint32_t seen_ = 0;  // consumer's
};
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));

bool set_sched(const char* table_name, bool fifo, int cpu) {
  if (!fifo) return false;
  bool rt = false;
  daemon::ThreadSpec spec = daemon::thread_spec(table_name);
  spec.cpu = cpu;
  try {
    daemon::apply_to_current_thread(spec, config::RealtimeMode::kEnforce, &rt);
  } catch (const std::exception&) {
    return false;  // reported through the `fifo` counter
  }
  return rt && sched_getscheduler(0) == SCHED_FIFO;
}

void BM_LaserHandoff(benchmark::State& state) {
  const bool fifo = state.range(0) != 0;
  const int cpu = state.range(0) == 2 ? 1 : -1;  // 2: FIFO with both threads on CPU 1
  const bool futex = state.range(1) != 0;
  const pid_t daemon = start_daemon();
  daemon::Doorbell bell;
  FutexBell fbell;
  daemon::SampleQueue<hal::LaserScan> q("bench", 4, daemon::OverflowPolicy::kDropNewest,
                                        [](hal::LaserScan& s) {
                                          s.ranges_m.resize(2048);  // pre-fault the slot's pages
                                          s.ranges_m.clear();
                                        },
                                        futex ? nullptr : &bell);
  std::atomic<bool> stop{false};
  std::atomic<bool> consumer_fifo{false};
  const std::size_t n_max = static_cast<std::size_t>(state.max_iterations) + 16;
  std::vector<double> lat_us(n_max, 0.0);  // written now: no page fault while measuring
  std::size_t n = 0;
  std::atomic<bool> consumer_ready{false};
  std::thread consumer([&] {
    consumer_fifo = set_sched("tracker", fifo, cpu);
    consumer_ready = true;
    while (!stop.load()) {
      if (futex) fbell.wait(kConsumerTimeout);
      else bell.wait(kConsumerTimeout);
      while (hal::LaserScan* s = q.pop()) {
        const auto now = hal::Clock::now();
        if (n < lat_us.size()) lat_us[n++] = std::chrono::duration<double, std::micro>(now - q.published_at()).count();
        benchmark::DoNotOptimize(s->ranges_m.data());
        q.release();
      }
    }
  });
  while (!consumer_ready.load()) std::this_thread::yield();
  // the producer is the laser driver thread (the benchmark's own thread)
  sched_param old_sp{};
  const int old_policy = sched_getscheduler(0);
  sched_getparam(0, &old_sp);
  const bool producer_fifo = set_sched("laser_low", fifo, cpu);
  std::uint64_t seq = 0;
  for (auto _ : state) {
    hal::LaserScan& s = q.acquire();
    s.header.seq = seq++;
    s.ranges_m.assign(1081, 2.0f);
    q.publish();
    if (futex) fbell.ring();
    // a driver produces at its sensor rate; 1 ms keeps the consumer idle in between
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  sched_setscheduler(0, old_policy, &old_sp);  // back to normal for the next run
  cpu_set_t all;
  CPU_ZERO(&all);
  for (int c = 0; c < CPU_SETSIZE; ++c) CPU_SET(c, &all);
  sched_setaffinity(0, sizeof all, &all);
  stop = true;
  if (futex) fbell.ring();
  else bell.ring();
  consumer.join();
  if (daemon > 0) {
    kill(daemon, SIGTERM);
    waitpid(daemon, nullptr, 0);
  }
  lat_us.resize(n);
  std::sort(lat_us.begin(), lat_us.end());
  if (!lat_us.empty()) {
    state.counters["median_us"] = lat_us[lat_us.size() / 2];
    state.counters["p99_us"] = lat_us[std::min(lat_us.size() - 1, lat_us.size() * 99 / 100)];
    state.counters["p999_us"] = lat_us[std::min(lat_us.size() - 1, lat_us.size() * 999 / 1000)];
    state.counters["max_us"] = lat_us.back();
  }
  state.counters["samples"] = static_cast<double>(n);
  state.counters["dropped"] = static_cast<double>(q.counters().dropped);
  state.counters["fifo"] = producer_fifo && consumer_fifo.load() ? 1 : 0;
  state.counters["daemon_running"] = daemon > 0 ? 1 : 0;
}
BENCHMARK(BM_LaserHandoff)
    ->ArgNames({"fifo", "futex"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({2, 0})
    ->Iterations(3000)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
