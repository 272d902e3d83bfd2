// ROS 2 topics as the daemon's sensors (issue 17 item 3, Tests): an independent peer on
// Fast DDS plays the demo scenario into DDS as a robot's ROS 2 drivers would (the two
// laser scans as sensor_msgs/LaserScan, BEST_EFFORT; odometry as nav_msgs/Odometry,
// RELIABLE; encoded with Fast CDR, wall-clock stamps), the daemon runs with the `ros2`
// laser and odometry drivers and its ros2 sink, and the peer reads /people back. The same
// scenario is then run with the `sim` laser and odometry drivers in the daemon. Both runs
// are scored against the simulator's ground truth the same way; the ros2 run must find the
// same persons as the sim run, about as often, and about as precisely.
// In a network namespace with only lo (tests/dds/netns.sh), both stacks on their
// loopback-only profiles (config/dds/).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "daemon/daemon.hpp"
#include "daemon/log.hpp"
#include "daemon/sinks/sink.hpp"
#include "drivers/sim/devices.hpp"
#include "drivers/sim/world.hpp"
#include "tests/dds/fastcdr_decode.hpp"
#include "tests/dds/fastcdr_encode.hpp"
#include "tests/dds/fastdds_peer.hpp"
#include "tests/dds/only_loopback.hpp"
#include "tests/dds/origin_probe.hpp"
#include "tools/attentionctl/client.hpp"

namespace {

using namespace att;
using namespace att::testing;
using namespace std::chrono_literals;

constexpr int kDomain = 25;
constexpr double kRunS = 24.0;  // the demo: Alice in the room ~1-23 s, Bob passing behind
const std::string kScenario = std::string(ATT_SOURCE_ROOT) + "/config/scenarios/demo.yaml";

std::chrono::nanoseconds wall_minus_steady() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()) -
         std::chrono::duration_cast<std::chrono::nanoseconds>(hal::Clock::now().time_since_epoch());
}
RosTime ros_time(hal::Time t, std::chrono::nanoseconds offset) {
  const std::int64_t n = (t.time_since_epoch() + offset).count();
  return {static_cast<int32_t>(n / 1000000000), static_cast<uint32_t>(n % 1000000000)};
}

std::string write_config(const std::string& lasers_and_odometry) {
  const std::string path = "/tmp/att-ros2-backends-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream f(path);
  f << "daemon: {realtime: off, print_events: false}\n"
       "sim: {scenario: " << kScenario << "}\n"
       "ros2: {enabled: true, domain_id: " << kDomain << ", dds_config: " << loopback_config() << "}\n"
       "devices: {laser_low: " << lasers_and_odometry << ", laser_high: " << lasers_and_odometry
    << ", odometry: " << lasers_and_odometry << ", tof: {driver: none}, colour: {driver: none}, joints: {driver: none}}\n";
  return path;
}

/// How one run's /people compare with the ground truth.
struct Score {
  std::size_t samples = 0, persons = 0, near = 0;  ///< persons within 0.5 m of a present truth person
  std::size_t visible = 0, found = 0;  ///< truth persons in view (< 5 m, inside the lasers' 270 deg), with a track < 0.5 m
  std::map<std::string, std::size_t> found_by_name;
  std::vector<double> latency_ms;  ///< scan stamp -> /people at the peer
  double precision() const { return persons ? double(near) / double(persons) : 0.0; }
  double recall() const { return visible ? double(found) / double(visible) : 0.0; }
};

Score score(const std::vector<RawSample>& people, const sim::World& world, std::chrono::nanoseconds offset) {
  Score s;
  for (const auto& raw : people) {
    const PeopleMsg m = decode_people(raw.bytes);
    const hal::Time t(hal::Duration(std::int64_t(m.header.stamp.sec) * 1000000000 + m.header.stamp.nanosec) - offset);
    const double st = world.sim_seconds(t);
    if (st < 3.0 || st > kRunS - 1.0) continue;  // the tracker's start; the end of the run
    ++s.samples;
    if (!m.people.empty()) {
      const double rx = std::chrono::duration<double>(raw.received.time_since_epoch()).count();
      s.latency_ms.push_back((rx - m.header.stamp.seconds()) * 1e3);
    }
    const sim::GroundTruth gt = world.ground_truth(t);
    for (const auto& p : m.people) {
      ++s.persons;
      double best = 1e9;
      for (const auto& g : gt.persons)
        if (g.present) best = std::min(best, std::hypot(g.position_m.x() - p.position.x, g.position_m.y() - p.position.y));
      if (best < 0.5) ++s.near;
    }
    const Eigen::Isometry3d base_to_world = gt.world_to_base;  // the robot's pose (base in world)
    for (const auto& g : gt.persons) {
      if (!g.present) continue;
      const Eigen::Vector3d in_base = base_to_world.inverse() * g.position_m;
      const double range = std::hypot(in_base.x(), in_base.y());
      const double bearing = std::atan2(in_base.y(), in_base.x());
      if (range > 5.0 || std::abs(bearing) > 130.0 * M_PI / 180.0) continue;
      ++s.visible;
      for (const auto& p : m.people)
        if (std::hypot(g.position_m.x() - p.position.x, g.position_m.y() - p.position.y) < 0.5) {
          ++s.found;
          ++s.found_by_name[g.name];
          break;
        }
    }
  }
  std::sort(s.latency_ms.begin(), s.latency_ms.end());
  return s;
}

void print(const char* what, const Score& s) {
  std::fprintf(stderr, "%s: %zu /people samples, %zu persons, %zu within 0.5 m (%.3f); %zu of %zu truth persons in view "
               "found (%.3f);", what, s.samples, s.persons, s.near, s.precision(), s.found, s.visible, s.recall());
  for (const auto& [n, k] : s.found_by_name) std::fprintf(stderr, " %s %zu", n.c_str(), k);
  if (!s.latency_ms.empty())
    std::fprintf(stderr, "; scan stamp -> /people at the peer p50 %.2f ms, p99 %.2f ms, max %.2f ms",
                 s.latency_ms[s.latency_ms.size() / 2],
                 s.latency_ms[std::min(s.latency_ms.size() - 1, s.latency_ms.size() * 99 / 100)], s.latency_ms.back());
  std::fprintf(stderr, "\n");
}

/// The ros2 drivers' state as status reports it.
nlohmann::json drivers_status(const std::string& socket) {
  att::ctl::Client c(socket);
  return c.request("status")["result"]["drivers"];
}

TEST(Ros2Backends, TheFastDdsPeersScansAndOdometryGiveTheSamePersonsAsTheSimDrivers) {
  const std::string others = non_loopback_interfaces();
  ASSERT_TRUE(others.empty()) << "network interfaces besides lo: " << others << "-- run through tests/dds/netns.sh";
  daemon::init_logging("warn");

  FastDdsPeer peer(kDomain, std::string(ATT_SOURCE_ROOT) + "/config/dds/fastdds-loopback.xml");
  const int people = peer.subscribe("rt/people", "people_msgs::msg::dds_::People_", PeerQos::kDefault);
  const int w_low = peer.advertise("rt/laser_low/scan", "sensor_msgs::msg::dds_::LaserScan_", PeerQos::kSensor);
  const int w_high = peer.advertise("rt/laser_high/scan", "sensor_msgs::msg::dds_::LaserScan_", PeerQos::kSensor);
  const int w_odom = peer.advertise("rt/odom", "nav_msgs::msg::dds_::Odometry_", PeerQos::kDefault);  // RELIABLE
  const int graph =
      peer.subscribe("ros_discovery_info", "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_", PeerQos::kLatched);

  // ---- run 1: the daemon on the ros2 drivers, the peer plays the scenario ----
  Score via_ros2;
  {
    daemon::Options o;
    o.config_path = write_config("{driver: ros2}");
    o.print_events = 0;
    o.socket_path = "/tmp/att-ros2-backends-" + std::to_string(::getpid()) + ".sock";
    daemon::Daemon d(o);
    d.start();
    for (int i = 0; i < 200 && (peer.matched_readers(w_low) == 0 || peer.matched_readers(w_high) == 0 ||
                                peer.matched_readers(w_odom) == 0 || peer.matched_writers(people) == 0);
         ++i)
      std::this_thread::sleep_for(50ms);
    ASSERT_EQ(peer.matched_readers(w_low), 1);
    ASSERT_EQ(peer.matched_readers(w_high), 1);
    ASSERT_EQ(peer.matched_readers(w_odom), 1);
    // the daemon's readers have matched the peer's writers too (discovery is not symmetric)
    for (int i = 0; i < 100; ++i) {
      const auto st = drivers_status(o.socket_path);
      if (st["laser_low"]["reason"].get<std::string>().find("(1 writers matched)") != std::string::npos &&
          st["laser_high"]["reason"].get<std::string>().find("(1 writers matched)") != std::string::npos)
        break;
      std::this_thread::sleep_for(50ms);
    }
    const auto waiting = drivers_status(o.socket_path);
    EXPECT_EQ(waiting["laser_low"]["driver"], "ros2");
    EXPECT_EQ(waiting["laser_low"]["health"], "degraded") << "no sample yet: " << waiting.dump();

    auto world = std::make_shared<sim::World>(sim::load_scenario(kScenario), hal::RobotGeometry{}, sim::SensorProfiles{});
    world->set_t0(hal::Clock::now());
    const auto offset = wall_minus_steady();
    std::atomic<bool> stop{false};
    std::vector<std::thread> players;
    auto play_laser = [&](int which, int writer, const std::string& frame) {
      YAML::Node none;
      config::Reader r(none, "peer", "laser");
      auto dev = sim::make_sim_laser(world, which, r);
      dev->start();
      hal::LaserScan s;
      while (!stop.load()) {
        if (dev->read(s, 100ms) != hal::ReadStatus::kOk) continue;
        ScanValues v;
        v.angle_min = s.angle_min_rad;
        v.angle_increment = s.angle_increment_rad;
        v.angle_max = s.angle_min_rad + s.angle_increment_rad * static_cast<float>(s.ranges_m.size() - 1);
        v.time_increment = s.time_increment_s;
        v.scan_time = s.time_increment_s * static_cast<float>(s.ranges_m.size());
        v.range_min = s.range_min_m;
        v.range_max = s.range_max_m;
        v.ranges = s.ranges_m;
        v.intensities = s.intensities;
        peer.write(writer, encode_scan(ros_time(s.header.stamp, offset), frame, v));
      }
      dev->stop();
    };
    players.emplace_back(play_laser, 0, w_low, "laser_low");
    players.emplace_back(play_laser, 1, w_high, "laser_high");
    players.emplace_back([&] {
      YAML::Node none;
      config::Reader r(none, "peer", "odometry");
      auto dev = sim::make_sim_odometry(world, r);
      dev->start();
      hal::Odometry s;
      while (!stop.load()) {
        if (dev->read(s, 100ms) != hal::ReadStatus::kOk) continue;
        peer.write(w_odom, encode_odometry(ros_time(s.header.stamp, offset), "odom", "base_link", s.x_m, s.y_m,
                                           s.yaw_rad, s.vx_m_s, s.vy_m_s, s.wz_rad_s));
      }
      dev->stop();
    });
    std::this_thread::sleep_for(std::chrono::duration<double>(kRunS));
    const auto running = drivers_status(o.socket_path);
    stop = true;
    for (auto& t : players) t.join();
    d.stop();
    for (const char* role : {"laser_low", "laser_high", "odometry"}) {
      EXPECT_EQ(running[role]["driver"], "ros2") << role;
      EXPECT_GT(running[role]["samples"].get<int>(), role[0] == 'o' ? 100 : 500) << role << ": " << running[role].dump();
      EXPECT_EQ(running[role]["errors"], 0) << role << ": " << running[role].dump();
    }
    // one participant: the node lists the sink's look_at reader and the three drivers' readers
    const auto infos = peer.samples(graph);
    ASSERT_FALSE(infos.empty()) << "no ros_discovery_info";
    const auto info = decode_participant_info(infos.back().bytes, 24);
    ASSERT_EQ(info.nodes.size(), 1u);
    EXPECT_EQ(info.nodes[0].readers.size(), 4u) << "look_at + laser_low + laser_high + odometry";
    via_ros2 = score(peer.samples(people), *world, offset);
    print("ros2 drivers", via_ros2);
  }

  // ---- run 2: the same scenario on the sim drivers inside the daemon ----
  Score via_sim;
  {
    const std::size_t before = peer.samples(people).size();
    std::atomic<std::int64_t> origin_ns{0};
    daemon::Options o;
    o.config_path = write_config("{driver: sim}");
    o.print_events = 0;
    o.socket_path = "/tmp/att-ros2-backends-sim-" + std::to_string(::getpid()) + ".sock";
    o.extra_sinks.push_back([&]() -> std::unique_ptr<daemon::Sink> { return std::make_unique<OriginProbe>(origin_ns); });
    daemon::Daemon d(o);
    d.start();
    std::this_thread::sleep_for(std::chrono::duration<double>(kRunS));
    d.stop();
    sim::World world(sim::load_scenario(kScenario), hal::RobotGeometry{}, sim::SensorProfiles{});
    world.set_t0(hal::Time(hal::Duration(origin_ns.load())));
    auto all = peer.samples(people);
    std::vector<RawSample> mine(all.begin() + static_cast<long>(before), all.end());
    via_sim = score(mine, world, wall_minus_steady());
    print("sim drivers", via_sim);
  }

  // ---- the same persons, as often and as precisely (within a tolerance) ----
  ASSERT_GT(via_sim.samples, 200u);
  ASSERT_GT(via_ros2.samples, 200u);
  ASSERT_GT(via_sim.visible, 200u) << "the scenario has persons in view";
  EXPECT_GE(via_ros2.precision(), 0.9);
  EXPECT_GE(via_ros2.precision(), via_sim.precision() - 0.05);
  EXPECT_GE(via_ros2.recall(), via_sim.recall() - 0.1);
  EXPECT_GE(via_ros2.recall(), 0.6);
  std::set<std::string> names_sim, names_ros2;
  for (const auto& [n, k] : via_sim.found_by_name)
    if (k >= 20) names_sim.insert(n);
  for (const auto& [n, k] : via_ros2.found_by_name)
    if (k >= 20) names_ros2.insert(n);
  EXPECT_FALSE(names_sim.empty());
  EXPECT_EQ(names_ros2, names_sim) << "the persons tracked in >= 20 samples";
}

// Malformed scans from the peer: what Cyclone cannot deserialise never arrives but is
// counted from Cyclone's log, what decodes but is not a scan (no ranges, a stamp of
// another clock) is counted by the driver; the daemon stays up.
TEST(Ros2Backends, MalformedScansAreDroppedAndCountedTheDaemonStaysUp) {
  const std::string others = non_loopback_interfaces();
  ASSERT_TRUE(others.empty()) << "network interfaces besides lo: " << others << "-- run through tests/dds/netns.sh";
  daemon::init_logging("warn");
  FastDdsPeer peer(kDomain + 1, std::string(ATT_SOURCE_ROOT) + "/config/dds/fastdds-loopback.xml");
  const int w = peer.advertise("rt/laser_low/scan", "sensor_msgs::msg::dds_::LaserScan_", PeerQos::kSensor);
  daemon::Options o;
  o.config_path = "/tmp/att-ros2-backends-bad-" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream f(o.config_path);
    f << "daemon: {realtime: off, print_events: false}\n"
         "ros2: {domain_id: " << kDomain + 1 << ", dds_config: " << loopback_config() << "}\n"
         "devices: {laser_low: {driver: ros2}, laser_high: {driver: none}, odometry: {driver: none}, tof: {driver: none},"
         " colour: {driver: none}, joints: {driver: none}}\n";
  }
  o.print_events = 0;
  o.socket_path = "/tmp/att-ros2-backends-bad-" + std::to_string(::getpid()) + ".sock";
  daemon::Daemon d(o);
  d.start();
  for (int i = 0; i < 100 && drivers_status(o.socket_path)["laser_low"]["reason"].get<std::string>().find(
                                 "(1 writers matched)") == std::string::npos;
       ++i)
    std::this_thread::sleep_for(50ms);
  ASSERT_EQ(peer.matched_readers(w), 1);

  const auto offset = wall_minus_steady();
  ScanValues v;
  v.angle_min = -2.f;
  v.angle_increment = 0.01f;
  v.angle_max = -2.f + 0.01f * 99;
  v.range_max = 30.f;
  v.ranges.assign(100, 3.f);
  const auto good = encode_scan(ros_time(hal::Clock::now(), offset), "laser", v);
  std::vector<std::uint8_t> short_sample(good.begin(), good.begin() + 20);
  std::vector<std::uint8_t> huge = good;  // ranges count 2^31
  const std::size_t count_at = 4 + 8 + 4 + 6 + 2 + 7 * 4;  // header (stamp, "laser\0" + pad), 7 floats
  huge[count_at] = 0, huge[count_at + 1] = 0, huge[count_at + 2] = 0, huge[count_at + 3] = 0x80;
  ScanValues empty = v;
  empty.ranges.clear();
  for (const auto& b : {short_sample, huge, std::vector<std::uint8_t>{}}) EXPECT_TRUE(peer.write(w, b));
  EXPECT_TRUE(peer.write(w, encode_scan(ros_time(hal::Clock::now(), offset), "laser", empty)));
  EXPECT_TRUE(peer.write(w, encode_scan(ros_time(hal::Clock::now() - 100s, offset), "laser", v)));
  nlohmann::json st;
  for (int i = 0; i < 100; ++i) {
    st = drivers_status(o.socket_path)["laser_low"];
    if (st["errors"].get<int>() >= 4) break;
    std::this_thread::sleep_for(50ms);
  }
  std::fprintf(stderr, "peer: laser_low after the malformed scans: %s\n", st.dump().c_str());
  EXPECT_EQ(st["errors"], 4) << "short and 2^31 ranges (Cyclone drops them: counted from its log), no ranges and a "
                                "stamp 100 s off (the driver); the empty one shows up nowhere";
  EXPECT_EQ(st["samples"], 0);
  for (int i = 0; i < 20; ++i) {
    EXPECT_TRUE(peer.write(w, encode_scan(ros_time(hal::Clock::now(), offset), "laser", v)));
    std::this_thread::sleep_for(25ms);
  }
  for (int i = 0; i < 100; ++i) {
    st = drivers_status(o.socket_path)["laser_low"];
    if (st["samples"].get<int>() >= 20) break;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_GE(st["samples"].get<int>(), 18) << st.dump() << " (BEST_EFFORT: a lost one is possible)";
  EXPECT_EQ(st["errors"], 4);
  att::ctl::Client c(o.socket_path);
  EXPECT_TRUE(c.request("ping")["ok"].get<bool>());
  d.stop();
}

}  // namespace
