// Benchmarks of the CANopen driver.
//
//   BM_SdoEncodeParse, BM_PdoPackUnpack   the wire format (pure functions)
//   BM_MasterCycleStepped                 CPU time of one master cycle + 3 simulated drives
//   BM_SyncJitter/<rt_priority>           the real-time fake set (master thread + 3 drive
//       threads on the in-process bus) for ATT_BENCH_CANOPEN_SECONDS (default 10 s). A
//       sniffer endpoint timestamps every SYNC at the moment the master sends it (the
//       in-process bus stamps on delivery) and every TPDO1. Counters (microseconds):
//         period_dev_p50/p99/max  |SYNC-to-SYNC interval - 10 ms|   (cycle jitter)
//         late_p99/max            SYNC time - its ideal slot t0 + k*T (after removing the
//                                 constant offset), i.e. the drift-free lateness
//         tpdo_p99                SYNC -> third TPDO1 (all drives answered)
//         overruns                cycles started more than one period late
//       rt_priority 0 = SCHED_OTHER; 80 = SCHED_FIFO 80 for the master thread.
// Run it under load (docs/eval/canopen.md):  two busy loops + this benchmark.
#include <benchmark/benchmark.h>
#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>
#include <vector>

#include "drivers/canopen/factory.hpp"
#include "drivers/canopen/protocol.hpp"

using namespace att;
using namespace att::drivers::canopen;
using namespace std::chrono_literals;

namespace {

void BM_SdoEncodeParse(benchmark::State& st) {
  std::uint32_t v = 0;
  for (auto _ : st) {
    const CanFrame f = make_sdo_upload_response(3, 0x6064, 0, v++, 4);
    const auto m = parse_sdo(f);
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_SdoEncodeParse);

void BM_PdoPackUnpack(benchmark::State& st) {
  const std::vector<PdoMapEntry> map{{kObjStatusword, 0, 16}, {kObjPositionActual, 0, 32}};
  std::uint32_t v = 0;
  for (auto _ : st) {
    const auto f = pack_pdo(0x181, map, {0x1637, v++});
    const auto u = unpack_pdo(*f, map);
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_PdoPackUnpack);

void BM_MasterCycleStepped(benchmark::State& st) {
  CanopenParams p;
  apply_geometry(p, hal::RobotGeometry());
  auto bus = InProcBus::create();
  std::vector<std::unique_ptr<Cia402SimDrive>> drives;
  for (std::size_t j = 0; j < 3; ++j) {
    drives.push_back(std::make_unique<Cia402SimDrive>(bus->endpoint("d"), sim_drive_params_for(p.joints[j])));
  }
  CanopenMaster m(p, bus->endpoint("m"));
  hal::Time t{};
  m.start_stepped(t);
  for (int i = 0; i < 2000 && !m.all_running(); ++i) {
    t += 1ms;
    for (auto& d : drives) d->step(t);
    m.step(t);
  }
  hal::JointCommand c;
  for (auto _ : st) {
    t += 10ms;  // one cycle per iteration
    c.target_rad[1] = std::sin(hal::to_seconds(t.time_since_epoch()));
    c.header.stamp = t;
    m.command(c);
    for (auto& d : drives) d->step(t);
    m.step(t);
  }
  st.counters["running"] = m.all_running() ? 1 : 0;
}
BENCHMARK(BM_MasterCycleStepped);

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::clamp(q * static_cast<double>(v.size() - 1), 0.0, static_cast<double>(v.size() - 1)));
  return v[i];
}

void BM_SyncJitter(benchmark::State& st) {
  const char* env = std::getenv("ATT_BENCH_CANOPEN_SECONDS");
  const double seconds = env ? std::atof(env) : 10.0;
  for (auto _ : st) {
    CanopenParams p;
    apply_geometry(p, hal::RobotGeometry());
    p.rt_priority = static_cast<int>(st.range(0));
    if (p.rt_priority > 2) {  // the sniffer / commanding thread: real-time below the drives
      sched_param sp{};
      sp.sched_priority = p.rt_priority - 2;
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    }
    FakeCanopenJointBus fake(p);
    auto sniff = fake.tap("sniffer");
    fake.start();
    hal::JointStates js;
    const hal::Time up = hal::Clock::now();
    while (!fake.master().all_running() && hal::Clock::now() - up < 5s) fake.read(js, 100ms);
    if (!fake.master().all_running()) {
      st.SkipWithError("drives did not come up");
      return;
    }
    CanFrame f;
    while (sniff->receive(f, 0ms) == RxStatus::kOk) {
    }
    // Keep the head moving (command from this thread, like the daemon's actuator thread).
    std::vector<hal::Time> syncs;
    std::vector<double> tpdo_us;
    syncs.reserve(static_cast<std::size_t>(seconds * 110));
    hal::Time last_sync{};
    int tpdos_since = 0;
    const hal::Time end = hal::Clock::now() + hal::from_seconds(seconds);
    hal::Time next_cmd = hal::Clock::now();
    while (hal::Clock::now() < end) {
      if (hal::Clock::now() >= next_cmd) {
        hal::JointCommand c;
        const double t = hal::to_seconds(hal::Clock::now() - up);
        c.target_rad = {0.5 * std::sin(t), 0.8 * std::sin(1.3 * t), 0.3 * std::sin(0.7 * t)};
        fake.command(c);
        next_cmd += 20ms;
      }
      if (sniff->receive(f, 5ms) != RxStatus::kOk) continue;
      if (is_sync(f)) {
        syncs.push_back(f.stamp);
        last_sync = f.stamp;
        tpdos_since = 0;
      } else if (classify(f).function == CobFunction::kTpdo && last_sync != hal::Time{}) {
        if (++tpdos_since == 3) tpdo_us.push_back(hal::to_seconds(f.stamp - last_sync) * 1e6);
      }
    }
    const CanopenCounters k = fake.master().canopen_counters();
    fake.stop();
    sched_param normal{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    const double period_us = 1e6 / p.sync_rate_hz;
    std::vector<double> dev, late;
    for (std::size_t i = 1; i < syncs.size(); ++i) {
      dev.push_back(std::abs(hal::to_seconds(syncs[i] - syncs[i - 1]) * 1e6 - period_us));
    }
    double min_off = 1e300;
    std::vector<double> off;
    for (std::size_t i = 0; i < syncs.size(); ++i) {
      off.push_back(hal::to_seconds(syncs[i] - syncs[0]) * 1e6 - static_cast<double>(i) * period_us);
      min_off = std::min(min_off, off.back());
    }
    for (double o : off) late.push_back(o - min_off);
    st.counters["syncs"] = static_cast<double>(syncs.size());
    st.counters["period_dev_p50_us"] = percentile(dev, 0.5);
    st.counters["period_dev_p99_us"] = percentile(dev, 0.99);
    st.counters["period_dev_max_us"] = dev.empty() ? 0 : *std::max_element(dev.begin(), dev.end());
    st.counters["late_p99_us"] = percentile(late, 0.99);
    st.counters["late_max_us"] = late.empty() ? 0 : *std::max_element(late.begin(), late.end());
    st.counters["tpdo_p99_us"] = percentile(tpdo_us, 0.99);
    st.counters["overruns"] = static_cast<double>(k.cycle_overruns);
    st.counters["rt_denied"] = k.rt_priority_failed ? 1 : 0;
    st.counters["healthy"] = fake.health().state == hal::HealthState::kOk ? 1 : 0;
  }
}
BENCHMARK(BM_SyncJitter)->Arg(0)->Arg(80)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
