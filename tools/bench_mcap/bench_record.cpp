// The cost of recording everything of the demo (issue 19: under 10 % of one core): one
// second of the demo scenario's samples (t = 9..10 s, two persons in view; rendered once
// by the simulator in lockstep before timing) written by the record sink's Recording
// (daemon/sinks/record.hpp: conversion to ROS 2 messages, CDR, MCAP chunks) per chunk
// compression. One iteration = one second of recording, so the CPU time per iteration is
// the share of one core the recording takes; counters: MB per minute of recording, and
// the compression ratio. Writes to $TMPDIR (page cache: the disk's own speed is not in it).
// Each iteration makes a new Recording (file, writer, buffers), as a recording of one
// second would; a long recording reuses its buffers, so it costs a little less.
//   bench_record [--benchmark_min_time=2]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "daemon/paths.hpp"
#include "daemon/settings.hpp"
#include "daemon/sinks/record.hpp"
#include "drivers/sim/devices.hpp"
#include "drivers/sim/lockstep.hpp"
#include "drivers/sim/world.hpp"

using namespace att;
using namespace att::daemon;

namespace {

struct Second : sim::LockstepVisitor {
  double from_s = 9.0;
  hal::Time t0{};
  std::vector<std::pair<int, hal::LaserScan>> scans;
  std::vector<hal::TofFrame> tof;
  std::vector<hal::ColourImage> colour;
  std::vector<hal::Odometry> odom;
  std::vector<hal::JointStates> joints;
  bool keep(hal::Time t) const { return hal::to_seconds(t - t0) >= from_s; }
  void on_laser(int w, const hal::LaserScan& s) override { if (keep(s.header.stamp)) scans.emplace_back(w, s); }
  void on_tof(const hal::TofFrame& f) override { if (keep(f.header.stamp)) tof.push_back(f); }
  void on_colour(const hal::ColourImage& c) override { if (keep(c.header.stamp)) colour.push_back(c); }
  void on_odometry(const hal::Odometry& o) override { if (keep(o.header.stamp)) odom.push_back(o); }
  void on_joints(const hal::JointStates& j) override { if (keep(j.header.stamp)) joints.push_back(j); }
};

const Second& demo_second() {
  static const Second s = [] {
    Second x;
    const std::string cfg = find_data("config/attentiond-fake.yaml");
    Settings st = load_settings(cfg);
    sim::Scenario sc = sim::load_scenario(find_data(st.scenario));
    for (const std::string& d : data_dirs()) sc.texture_dirs.push_back(d + "/config/objects");
    config::Reader sr(st.sim_sensors, st.file, "sim.sensors");
    sim::World world(sc, st.geometry, sim::read_sensor_profiles(sr));
    sim::LockstepOptions lo;
    lo.duration_s = x.from_s + 1.0;
    sim::Lockstep ls(world, lo);
    x.t0 = world.stamp_at(0);
    ls.run(x);
    std::fprintf(stderr, "bench_record: 1 s of the demo: %zu scans, %zu ToF, %zu colour, %zu odometry, %zu joint states\n",
                 x.scans.size(), x.tof.size(), x.colour.size(), x.odom.size(), x.joints.size());
    return x;
  }();
  return s;
}

void BM_RecordDemoSecond(benchmark::State& state) {
  const Second& s = demo_second();
  static const char* kComp[] = {"none", "lz4", "zstd"};
  RecordParams p;
  p.compression = kComp[state.range(0)];
  p.zstd_level = static_cast<int>(state.range(1));
  if (state.range(2) > 0) p.chunk_kb = static_cast<int>(state.range(2));
  p.chunk_crc = state.range(3) != 0;
  const std::string path = (std::filesystem::temp_directory_path() / ("bench_record_" + std::to_string(::getpid()) + ".mcap")).string();
  std::uint64_t bytes = 0, raw = 0;
  core::people::Tracks tracks(2);
  for (auto _ : state) {
    Recording r(path, p, RecordingInfo{});
    // in stamp order, as the sink merges its queues
    std::size_t a = 0, b = 0, c = 0, d = 0, e = 0;
    auto st = [](const auto& v, std::size_t i) { return i < v.size() ? v[i].header.stamp : hal::Time::max(); };
    while (true) {
      const hal::Time t[5] = {a < s.scans.size() ? s.scans[a].second.header.stamp : hal::Time::max(), st(s.tof, b),
                              st(s.colour, c), st(s.odom, d), st(s.joints, e)};
      int k = 0;
      for (int i = 1; i < 5; ++i) if (t[i] < t[k]) k = i;
      if (t[k] == hal::Time::max()) break;
      switch (k) {
        case 0: r.scan(s.scans[a].first == 1, s.scans[a].second); if (s.scans[a++].first == 1) r.tracks(tracks); break;
        case 1: r.tof(s.tof[b++]); break;
        case 2: r.colour(s.colour[c++]); break;
        case 3: r.odometry(s.odom[d++]); break;
        default: r.joints(s.joints[e++]); break;
      }
    }
    r.close();
    if (r.failed()) state.SkipWithError(r.error().c_str());
    bytes = r.bytes();
  }
  for (const auto& f : s.colour) raw += f.bgr.size();
  for (const auto& f : s.tof) raw += f.depth_m.size() * 16;
  std::filesystem::remove(path);
  state.counters["MB_per_min"] = static_cast<double>(bytes) * 60.0 / 1e6;
  state.counters["ratio"] = static_cast<double>(raw) / static_cast<double>(bytes);
  state.SetLabel(p.compression + (p.compression == "zstd" ? " level " + std::to_string(p.zstd_level) : "") + ", " +
                 std::to_string(p.chunk_kb) + " KiB chunks" + (p.chunk_crc ? ", chunk CRC" : ""));
}
// args: compression (0 none, 1 lz4, 2 zstd), zstd level, chunk KiB (0 = the default, 4096),
// chunk CRC (0 = the default: none, the codec's checksum; 1 = CRC-32 of the records)
BENCHMARK(BM_RecordDemoSecond)->Args({0, 0, 0, 0})->Args({0, 0, 0, 1})->Args({1, 0, 0, 0})->Args({1, 0, 0, 1})
    ->Args({2, 1, 0, 0})->Args({2, 1, 0, 1})->Args({2, 3, 0, 0})->Args({2, 1, 512, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
