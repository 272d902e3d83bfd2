// bench_ros2: what ROS 2 over DDS costs the daemon (issue 17, Speed and cost). Google
// Benchmark; every run starts DDS, so it must run in a network namespace with only lo:
//
//   tests/dds/netns.sh build/ci/tools/bench_ros2/bench_ros2 [--benchmark_repetitions=3]
//
// BM_Daemon/dds:0|1 starts `attentiond --fake --scenario config/scenarios/three_people.yaml`
// (three simulated people) as a child, without (0) or with (1) `--ros2`, while this process
// is a ROS 2 peer on Fast DDS (config/dds/fastdds-loopback.xml) subscribed to /people,
// /humans/bodies/tracked, /tf and the markers (with dds:0 it matches nothing). From 3 s
// after the daemon's socket answers it measures over a window (ATT_BENCH_WINDOW_S, 14 s):
//   cpu_pct        the daemon's CPU time (utime + stime of every thread) / window, % of a core
//   ros2_cpu_pct   the same for the ros2 sink's thread alone
//   tracker_cpu_pct  the same for the tracker's thread (its work per second)
//   tracker_p50_us, tracker_p99_us, tracker_max_us
//                  the tracker's loop time: status.threads.tracker.last_loop_us sampled
//                  every 50 ms (most passes only take odometry: the p50 is ~1 us, the p99
//                  is a pass with a scan), and max_loop_us at the end
//   people_p50_ms, people_p99_ms, people_max_ms, people_n
//                  scan stamp -> /people sample at this peer (the sample's header stamp,
//                  which is the tracks' = the scan's, against the receive time; dds:1 only)
// BM_Ros2In: the daemon on the `ros2` laser and odometry drivers (drivers/ros2in) fed by
// this process, which plays three_people's scans and odometry into DDS (Fast DDS, Fast
// CDR): cpu_pct, readers_cpu_pct (the three ros2_<role> reader threads), people_* (scan
// stamp -> /people at the peer through both DDS legs).
// Both also give the breakdown of scan stamp -> /people (pub_*, wake_*, write_*, wire_*,
// tail_*: set_breakdown below), and ATT_BENCH_ATTENTIOND runs another daemon binary.
// One iteration per run (manual time = the window). Results on stdout (Google Benchmark's
// console or --benchmark_format=json), progress on stderr.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "drivers/sim/devices.hpp"
#include "drivers/sim/world.hpp"
#include "tests/dds/fastcdr_decode.hpp"
#include "tests/dds/fastcdr_encode.hpp"
#include "tests/dds/fastdds_peer.hpp"
#include "tests/dds/only_loopback.hpp"
#include "tools/attentionctl/client.hpp"
#include "tools/common/proc.hpp"

namespace {

using namespace std::chrono_literals;
using att::testing::FastDdsPeer;
using att::testing::PeerQos;

constexpr int kDomain = 31;

double window_s() {
  const char* e = std::getenv("ATT_BENCH_WINDOW_S");
  return e ? std::max(1.0, std::atof(e)) : 14.0;
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

// people_n, people_p50_ms, people_p99_ms, people_max_ms: scan stamp (the /people header's)
// -> receive time at the peer, over the non-empty /people samples received in [wall0, wall1].
// Returns people_n.
std::size_t set_people_latency(benchmark::State& state, const FastDdsPeer& peer, int people,
                               std::chrono::system_clock::time_point wall0, std::chrono::system_clock::time_point wall1) {
  std::vector<double> lat;
  for (const auto& s : peer.samples(people)) {
    if (s.received < wall0 || s.received > wall1) continue;
    const auto m = att::testing::decode_people(s.bytes);
    if (m.people.empty()) continue;
    const double rx = std::chrono::duration<double>(s.received.time_since_epoch()).count();
    lat.push_back((rx - m.header.stamp.seconds()) * 1e3);
  }
  state.counters["people_n"] = static_cast<double>(lat.size());
  state.counters["people_p50_ms"] = pct(lat, 0.5);
  state.counters["people_p99_ms"] = pct(lat, 0.99);
  state.counters["people_max_ms"] = lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end());
  return lat.size();
}

// Where scan stamp -> /people goes, per /people sample: the sink's `ros2_timing` op (its
// stamp, when the tracker published the tracks, when the sink woke, when dds_write
// returned) joined by stamp with this peer's receive time:
//   pub_*     stamp -> tracks published (the driver, the tracker; with BM_Ros2In also the
//             inbound DDS leg and the ros2 reader thread)
//   wake_*    tracks published -> the ros2 sink's thread awake
//   write_*   awake -> dds_write of /people returned (conversion, the /people write)
//   wire_*    dds_write returned -> received by this peer (Cyclone -> Fast DDS on lo)
// p50 and p99 of each, and tail_*_ms: each stage's mean over the samples whose whole
// latency is at or over its p99 (which stage the tail comes from).
void set_breakdown(benchmark::State& state, const FastDdsPeer& peer, int people, const nlohmann::json& t,
                   std::chrono::system_clock::time_point wall0, std::chrono::system_clock::time_point wall1) {
  std::map<std::int64_t, std::array<std::int64_t, 3>> by_stamp;
  for (std::size_t i = 0; i < t["stamp_ns"].size(); ++i)
    by_stamp[t["stamp_ns"][i].get<std::int64_t>()] = {t["published_ns"][i].get<std::int64_t>(),
                                                      t["woken_ns"][i].get<std::int64_t>(),
                                                      t["written_ns"][i].get<std::int64_t>()};
  std::vector<std::array<double, 5>> rows;  // pub, wake, write, wire, total (ms)
  for (const auto& s : peer.samples(people)) {
    if (s.received < wall0 || s.received > wall1) continue;
    const auto m = att::testing::decode_people(s.bytes);
    if (m.people.empty()) continue;
    const std::int64_t st = static_cast<std::int64_t>(m.header.stamp.sec) * 1000000000 + m.header.stamp.nanosec;
    const auto it = by_stamp.find(st);
    if (it == by_stamp.end()) continue;
    const std::int64_t rx = std::chrono::duration_cast<std::chrono::nanoseconds>(s.received.time_since_epoch()).count();
    const auto& [pub, woken, written] = it->second;
    rows.push_back({(pub - st) * 1e-6, (woken - pub) * 1e-6, (written - woken) * 1e-6, (rx - written) * 1e-6,
                    (rx - st) * 1e-6});
  }
  state.counters["joined_n"] = static_cast<double>(rows.size());
  const char* names[4] = {"pub", "wake", "write", "wire"};
  std::vector<double> total;
  for (const auto& r : rows) total.push_back(r[4]);
  const double p99 = pct(total, 0.99);
  for (int k = 0; k < 4; ++k) {
    std::vector<double> v;
    double tail = 0;
    int nt = 0;
    for (const auto& r : rows) {
      v.push_back(r[k]);
      if (r[4] >= p99) tail += r[k], ++nt;
    }
    state.counters[std::string(names[k]) + "_p50_ms"] = pct(v, 0.5);
    state.counters[std::string(names[k]) + "_p99_ms"] = pct(v, 0.99);
    state.counters[std::string("tail_") + names[k] + "_ms"] = nt ? tail / nt : 0.0;
  }
}

nlohmann::json ros2_timing(const std::string& sock) {
  try {
    att::ctl::Client c(sock);
    const auto r = c.request("ros2_timing");
    if (r.value("ok", false)) return r["result"];
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_ros2: ros2_timing: %s\n", e.what());
  }
  return {{"stamp_ns", nlohmann::json::array()}};
}

// the daemon: ATT_BENCH_ATTENTIOND, else the one built with this benchmark
const char* attentiond_bin() {
  const char* e = std::getenv("ATT_BENCH_ATTENTIOND");
  return e && *e ? e : ATTENTIOND_BIN;
}

long long ticks(const std::map<int, att::tools::ThreadTicks>& t, const char* only = nullptr) {
  long long n = 0;
  for (const auto& [tid, v] : t)
    if (!only || v.name == only) n += v.ticks;
  return n;
}

void BM_Daemon(benchmark::State& state) {
  const bool dds = state.range(0) != 0;
  const double window = window_s();
  FastDdsPeer peer(kDomain, std::string(ATT_SOURCE_ROOT) + "/config/dds/fastdds-loopback.xml");
  const int people = peer.subscribe("rt/people", "people_msgs::msg::dds_::People_", PeerQos::kDefault);
  peer.subscribe("rt/humans/bodies/tracked", "hri_msgs::msg::dds_::IdsList_", PeerQos::kDefault);
  peer.subscribe("rt/tf", "tf2_msgs::msg::dds_::TFMessage_", PeerQos::kTf);
  peer.subscribe("rt/attentiond/markers", "visualization_msgs::msg::dds_::MarkerArray_", PeerQos::kDefault);
  for (auto _ : state) {
    const std::string sock = "/tmp/att-bench-ros2-" + std::to_string(::getpid()) + ".sock";
    const std::string scenario = std::string(ATT_SOURCE_ROOT) + "/config/scenarios/three_people.yaml";
    const pid_t pid = fork();
    if (pid == 0) {
      ::dup2(2, 1);  // the daemon's output on stderr: stdout is the results
      ::setenv("ROS_DOMAIN_ID", std::to_string(kDomain).c_str(), 1);
      const char* bin = attentiond_bin();
      if (dds)
        execl(bin, bin, "--fake", "--ros2", "--quiet", "--log-level", "error", "--scenario", scenario.c_str(),
              "--socket", sock.c_str(), static_cast<char*>(nullptr));
      else
        execl(bin, bin, "--fake", "--quiet", "--log-level", "error", "--scenario", scenario.c_str(), "--socket",
              sock.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    // up when its socket answers (start-up takes seconds on a loaded machine), then 3 s
    bool up = false;
    for (int i = 0; i < 600 && !up; ++i) {
      std::this_thread::sleep_for(50ms);
      try {
        att::ctl::Client c(sock);
        up = c.request("ping")["ok"].get<bool>();
      } catch (const std::exception&) {
      }
    }
    if (!up) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
      state.SkipWithError("attentiond did not answer within 30 s");
      break;
    }
    std::this_thread::sleep_for(3s);
    const auto a = att::tools::thread_ticks(pid);
    const auto t0 = std::chrono::steady_clock::now();
    const auto wall0 = std::chrono::system_clock::now();
    std::vector<double> loop_us;
    double max_us = 0;
    while (std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(window)) {
      std::this_thread::sleep_for(50ms);
      try {
        att::ctl::Client c(sock);
        const auto tr = c.request("status")["result"]["threads"]["tracker"];
        loop_us.push_back(tr["last_loop_us"].get<double>());
        max_us = tr["max_loop_us"].get<double>();
      } catch (const std::exception& e) {
        state.SkipWithError((std::string("status: ") + e.what()).c_str());
        break;
      }
    }
    const auto b = att::tools::thread_ticks(pid);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto wall1 = std::chrono::system_clock::now();
    const auto timing = dds ? ros2_timing(sock) : nlohmann::json{{"stamp_ns", nlohmann::json::array()}};
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
    state.SetIterationTime(wall);
    state.counters["cpu_pct"] = 100.0 * static_cast<double>(ticks(b) - ticks(a)) / hz / wall;
    state.counters["ros2_cpu_pct"] = 100.0 * static_cast<double>(ticks(b, "ros2") - ticks(a, "ros2")) / hz / wall;
    state.counters["tracker_cpu_pct"] = 100.0 * static_cast<double>(ticks(b, "tracker") - ticks(a, "tracker")) / hz / wall;
    state.counters["tracker_p50_us"] = pct(loop_us, 0.5);
    state.counters["tracker_p99_us"] = pct(loop_us, 0.99);
    state.counters["tracker_max_us"] = max_us;
    const std::size_t people_n = set_people_latency(state, peer, people, wall0, wall1);
    if (dds) set_breakdown(state, peer, people, timing, wall0, wall1);
    std::fprintf(stderr, "bench_ros2: dds %d: cpu %.1f %% of a core, tracker p50 %.0f us p99 %.0f us, %zu /people samples\n",
                 dds ? 1 : 0, state.counters["cpu_pct"].value, state.counters["tracker_p50_us"].value,
                 state.counters["tracker_p99_us"].value, people_n);
  }
}
BENCHMARK(BM_Daemon)->ArgName("dds")->Arg(0)->Arg(1)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// BM_Ros2In: the daemon on the `ros2` laser and odometry drivers; this process plays the
// three_people scenario into DDS (scans BEST_EFFORT, odometry RELIABLE, Fast CDR) and
// reads /people back: scan stamp -> /people at the peer through both DDS legs.
void BM_Ros2In(benchmark::State& state) {
  const double window = window_s();
  const std::string scenario = std::string(ATT_SOURCE_ROOT) + "/config/scenarios/three_people.yaml";
  FastDdsPeer peer(kDomain + 1, std::string(ATT_SOURCE_ROOT) + "/config/dds/fastdds-loopback.xml");
  const int people = peer.subscribe("rt/people", "people_msgs::msg::dds_::People_", PeerQos::kDefault);
  const int w_low = peer.advertise("rt/laser_low/scan", "sensor_msgs::msg::dds_::LaserScan_", PeerQos::kSensor);
  const int w_high = peer.advertise("rt/laser_high/scan", "sensor_msgs::msg::dds_::LaserScan_", PeerQos::kSensor);
  const int w_odom = peer.advertise("rt/odom", "nav_msgs::msg::dds_::Odometry_", PeerQos::kDefault);
  const std::string cfg = "/tmp/att-bench-ros2in-" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream f(cfg);
    f << "daemon: {realtime: off, print_events: false}\n"
         "ros2: {enabled: true, domain_id: " << kDomain + 1 << ", dds_config: " << att::testing::loopback_config()
      << "}\ndevices: {laser_low: {driver: ros2}, laser_high: {driver: ros2}, odometry: {driver: ros2}, "
         "tof: {driver: none}, colour: {driver: none}, joints: {driver: none}}\n";
  }
  for (auto _ : state) {
    const std::string sock = "/tmp/att-bench-ros2in-" + std::to_string(::getpid()) + ".sock";
    const pid_t pid = fork();
    if (pid == 0) {
      ::dup2(2, 1);  // the daemon's output on stderr: stdout is the results
      const char* bin = attentiond_bin();
      execl(bin, bin, "--config", cfg.c_str(), "--quiet", "--log-level", "error", "--socket", sock.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    bool up = false;
    for (int i = 0; i < 600 && !up; ++i) {
      std::this_thread::sleep_for(50ms);
      up = peer.matched_readers(w_low) > 0 && peer.matched_readers(w_high) > 0 && peer.matched_readers(w_odom) > 0 &&
           peer.matched_writers(people) > 0;
    }
    if (!up) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
      state.SkipWithError("the daemon's readers did not match within 30 s");
      break;
    }
    std::this_thread::sleep_for(1s);  // its readers match the peer's writers too
    auto world = std::make_shared<att::sim::World>(att::sim::load_scenario(scenario), att::hal::RobotGeometry{},
                                                   att::sim::SensorProfiles{});
    world->set_t0(att::hal::Clock::now());
    const auto offset = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch()) -
                        std::chrono::duration_cast<std::chrono::nanoseconds>(att::hal::Clock::now().time_since_epoch());
    auto ros = [&](att::hal::Time t) {
      const std::int64_t n = (t.time_since_epoch() + offset).count();
      return att::testing::RosTime{static_cast<int32_t>(n / 1000000000), static_cast<uint32_t>(n % 1000000000)};
    };
    std::atomic<bool> stop{false};
    std::vector<std::thread> players;
    for (int which : {0, 1}) {
      players.emplace_back([&, which] {
        YAML::Node none;
        att::config::Reader r(none, "bench", "laser");
        auto dev = att::sim::make_sim_laser(world, which, r);
        dev->start();
        att::hal::LaserScan s;
        while (!stop.load()) {
          if (dev->read(s, 100ms) != att::hal::ReadStatus::kOk) continue;
          att::testing::ScanValues v;
          v.angle_min = s.angle_min_rad;
          v.angle_increment = s.angle_increment_rad;
          v.angle_max = s.angle_min_rad + s.angle_increment_rad * static_cast<float>(s.ranges_m.size() - 1);
          v.time_increment = s.time_increment_s;
          v.range_min = s.range_min_m;
          v.range_max = s.range_max_m;
          v.ranges = s.ranges_m;
          peer.write(which ? w_high : w_low,
                     att::testing::encode_scan(ros(s.header.stamp), which ? "laser_high" : "laser_low", v));
        }
        dev->stop();
      });
    }
    players.emplace_back([&] {
      YAML::Node none;
      att::config::Reader r(none, "bench", "odometry");
      auto dev = att::sim::make_sim_odometry(world, r);
      dev->start();
      att::hal::Odometry s;
      while (!stop.load()) {
        if (dev->read(s, 100ms) != att::hal::ReadStatus::kOk) continue;
        peer.write(w_odom, att::testing::encode_odometry(ros(s.header.stamp), "odom", "base_link", s.x_m, s.y_m, s.yaw_rad,
                                                         s.vx_m_s, s.vy_m_s, s.wz_rad_s));
      }
      dev->stop();
    });
    std::this_thread::sleep_for(2s);  // the tracker's first tracks
    const auto a = att::tools::thread_ticks(pid);
    const auto wall0 = std::chrono::system_clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(window));
    const auto b = att::tools::thread_ticks(pid);
    const auto wall1 = std::chrono::system_clock::now();
    stop = true;
    for (auto& t : players) t.join();
    const auto timing = ros2_timing(sock);
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    const double wall = std::chrono::duration<double>(wall1 - wall0).count();
    const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
    state.SetIterationTime(wall);
    state.counters["cpu_pct"] = 100.0 * static_cast<double>(ticks(b) - ticks(a)) / hz / wall;
    double readers = 0;
    for (const char* n : {"ros2_laser_low", "ros2_laser_high", "ros2_odometry"})
      readers += 100.0 * static_cast<double>(ticks(b, n) - ticks(a, n)) / hz / wall;
    state.counters["readers_cpu_pct"] = readers;
    const std::size_t people_n = set_people_latency(state, peer, people, wall0, wall1);
    set_breakdown(state, peer, people, timing, wall0, wall1);
    std::fprintf(stderr, "bench_ros2: ros2 drivers: cpu %.1f %% (readers %.1f %%), %zu /people samples, p99 %.2f ms\n",
                 state.counters["cpu_pct"].value, readers, people_n, state.counters["people_p99_ms"].value);
  }
  std::remove(cfg.c_str());
}
BENCHMARK(BM_Ros2In)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help") {
      std::printf("usage: tests/dds/netns.sh bench_ros2 [Google Benchmark flags]\n"
                  "  attentiond --fake on three_people.yaml without / with --ros2; a Fast DDS peer in this process.\n"
                  "  Counters: cpu_pct, ros2_cpu_pct, tracker_cpu_pct, tracker_p50/p99/max_us, people_p50/p99/max_ms, people_n.\n"
                  "  With DDS also the breakdown of scan stamp -> /people (the daemon's ros2_timing op joined with the\n"
                  "  peer's receive times): pub/wake/write/wire_p50/p99_ms, tail_<stage>_ms, joined_n.\n"
                  "  ATT_BENCH_WINDOW_S: measuring window per run (default 14 s).\n"
                  "  ATT_BENCH_ATTENTIOND: the attentiond binary to run (default: the one built with it).\n");
      benchmark::Initialize(&argc, argv);
      benchmark::PrintDefaultHelp();
      return 0;
    }
  const std::string others = att::testing::non_loopback_interfaces();
  if (!others.empty()) {
    std::fprintf(stderr, "bench_ros2: error: network interfaces besides lo (%s): run it through tests/dds/netns.sh\n",
                 others.c_str());
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
