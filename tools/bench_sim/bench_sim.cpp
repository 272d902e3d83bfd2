// Simulator benchmarks. The counter x_realtime = simulated seconds per CPU second of one
// core (issue 3 asks for >= 5 with two lasers at 40 Hz, ToF and colour at 30 Hz and three
// people: BM_LockstepFull). Everything runs in the benchmark's one thread (the lockstep
// simulator and the renderers start no threads) and the rate is taken over CPU time, so
// it measures one core; pin it to one for stable figures on a shared machine:
//   taskset -c 1 build/<dir>/tools/bench_sim/bench_sim --benchmark_filter=Lockstep
#include <benchmark/benchmark.h>

#include "drivers/sim/laser.hpp"
#include "drivers/sim/lockstep.hpp"
#include "drivers/sim/world.hpp"

namespace {

using namespace att;

const sim::World& world() {
  static const sim::World w(sim::load_scenario(std::string(ATT_SOURCE_ROOT) + "/config/scenarios/three_people.yaml"),
                            hal::RobotGeometry{}, sim::SensorProfiles{});
  return w;
}

void BM_Scene(benchmark::State& st) {
  const auto& w = world();
  double s = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(w.scene(w.stamp_at(s)));
    s = s > 19 ? 0 : s + 0.025;
  }
}
BENCHMARK(BM_Scene);

void BM_GroundTruth(benchmark::State& st) {
  const auto& w = world();
  double s = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(w.ground_truth(w.stamp_at(s)));
    s = s > 19 ? 0 : s + 0.025;
  }
}
BENCHMARK(BM_GroundTruth);

void BM_LaserScan(benchmark::State& st) {  // scene(t) + one 1081-beam scan
  const auto& w = world();
  hal::LaserScan scan;
  double s = 0;
  std::uint64_t k = 0;
  for (auto _ : st) {
    w.render_laser(w.stamp_at(s), static_cast<int>(k & 1), k, scan);
    benchmark::DoNotOptimize(scan.ranges_m.data());
    s = s > 19 ? 0 : s + 0.0125;
    ++k;
  }
}
BENCHMARK(BM_LaserScan);

void BM_LaserScanOnly(benchmark::State& st) {  // the ray casting alone, scene prebuilt
  const auto& w = world();
  const sim::Scene scene = w.scene(w.stamp_at(5.0));
  const Eigen::Isometry3d T = w.base_pose(w.stamp_at(5.0)) * w.geometry().laser_low.transform();
  hal::LaserScan scan;
  std::uint64_t k = 0;
  for (auto _ : st) {
    sim::render_laser_scan(scene, T, w.sensors().laser_low, ++k, scan);
    benchmark::DoNotOptimize(scan.ranges_m.data());
  }
}
BENCHMARK(BM_LaserScanOnly);

void lockstep(benchmark::State& st, bool tof, bool colour) {
  const auto& w = world();
  constexpr double kSimSeconds = 2.0;
  double total = 0;
  for (auto _ : st) {
    sim::LockstepOptions o;
    o.duration_s = kSimSeconds;
    o.tof = tof;
    o.colour = colour;
    sim::Lockstep ls(w, o);
    sim::LockstepVisitor v;
    benchmark::DoNotOptimize(ls.run(v));
    total += kSimSeconds;
  }
  st.counters["x_realtime"] = benchmark::Counter(total, benchmark::Counter::kIsRate);
}

void BM_LockstepLaserWorld(benchmark::State& st) { lockstep(st, false, false); }
void BM_LockstepTof(benchmark::State& st) { lockstep(st, true, false); }
void BM_LockstepFull(benchmark::State& st) { lockstep(st, true, true); }
BENCHMARK(BM_LockstepLaserWorld)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LockstepTof)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LockstepFull)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
