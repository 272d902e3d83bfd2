#include "daemon/threads.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace att::daemon {

const ThreadSpec& thread_spec(std::string_view name) {
  for (const auto& s : kThreadTable) {
    if (s.name == name) return s;
  }
  throw std::out_of_range("no thread '" + std::string(name) + "' in the thread table");
}

std::string lock_memory(config::RealtimeMode mode) {
  // Only on the robot (enforce): locking everything a development build maps (OpenCV,
  // PCL and its VTK dependencies) makes ~0.5 GB resident for nothing.
  if (mode != config::RealtimeMode::kEnforce) return {};
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {};
  const std::string why = std::string("mlockall failed: ") + std::strerror(errno) +
                          " (raise LimitMEMLOCK / ulimit -l, or set realtime: warn)";
  if (mode == config::RealtimeMode::kEnforce) throw std::runtime_error(why);
  return why;
}

std::string apply_to_current_thread(const ThreadSpec& spec, config::RealtimeMode mode, bool* realtime_ok) {
  if (realtime_ok) *realtime_ok = false;
  const std::string name(spec.name.substr(0, 15));
  pthread_setname_np(pthread_self(), name.c_str());
  if (mode == config::RealtimeMode::kOff) return {};
  std::string why;
  if (spec.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(spec.cpu, &set);
    if (int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set)) {
      why = "cannot pin to CPU " + std::to_string(spec.cpu) + ": " + std::strerror(e);
    }
  }
  if (spec.policy == SchedPolicy::kFifo) {
    sched_param sp{};
    sp.sched_priority = spec.priority;
    if (int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp)) {
      why += (why.empty() ? "" : "; ") + std::string("SCHED_FIFO ") + std::to_string(spec.priority) +
             " refused: " + std::strerror(e) + " (needs CAP_SYS_NICE or LimitRTPRIO)";
    } else if (realtime_ok) {
      *realtime_ok = true;
    }
  }
  if (!why.empty() && mode == config::RealtimeMode::kEnforce) {
    throw std::runtime_error("thread " + name + ": " + why);
  }
  return why;
}

TableThread::TableThread(const ThreadSpec& spec, config::RealtimeMode mode, const config::ThreadOverride* ov,
                         std::function<void(LoopStats&)> body, std::function<void(const std::string&)> warn)
    : spec_(spec) {
  if (ov) {
    if (ov->priority >= 0) spec_.priority = ov->priority;
    if (ov->cpu >= -1) spec_.cpu = ov->cpu;
  }
  // Errors under kEnforce must stop the start: the thread reports them back before the
  // constructor returns.
  std::string enforce_error;
  std::atomic<int> phase{0};
  thread_ = std::thread([this, mode, body = std::move(body), warn = std::move(warn), &enforce_error, &phase] {
    bool rt = false;
    try {
      const std::string why = apply_to_current_thread(spec_, mode, &rt);
      if (!why.empty() && warn) warn(why);
    } catch (const std::exception& e) {
      enforce_error = e.what();
      phase.store(2);
      phase.notify_one();
      return;
    }
    stats_.realtime.store(rt);
    stats_.running.store(true);
    stats_.beat(hal::Clock::now());
    phase.store(1);
    phase.notify_one();
    body(stats_);
    stats_.running.store(false);
  });
  phase.wait(0);
  if (phase.load() == 2) {
    thread_.join();
    throw std::runtime_error(enforce_error);
  }
}

TableThread::~TableThread() { join(); }

void TableThread::join() {
  if (thread_.joinable()) thread_.join();
}

bool PeriodicTimer::wait(LoopStats& stats) {
  const hal::Time now = hal::Clock::now();
  bool on_time = true;
  if (now > next_) {
    stats.overruns.fetch_add(1, std::memory_order_relaxed);
    on_time = false;
    // re-anchor instead of bursting to catch up
    next_ = now + period_;
  } else {
    std::this_thread::sleep_until(next_);
    next_ += period_;
  }
  return on_time;
}

}  // namespace att::daemon
