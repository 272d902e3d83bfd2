#include "drivers/sim/devices.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

namespace att::sim {
namespace {

using namespace std::chrono_literals;

std::shared_ptr<World> make_world() {
  const auto dir = std::filesystem::temp_directory_path() / "att_sim_devices_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / "d.yaml";
  std::ofstream(p) << "name: d\nroom:\n  walls:\n    - {from_m: [3, -3], to_m: [3, 3]}\n"
                      "people:\n  - {start_m: [2, 0.5]}\n";
  auto w = std::make_shared<World>(load_scenario(p.string()), hal::RobotGeometry{}, SensorProfiles{});
  w->set_t0(hal::Clock::now());
  return w;
}

struct Params {
  explicit Params(const std::string& yaml) : node(YAML::Load(yaml)), reader(node, "params.yaml") {}
  YAML::Node node;
  config::Reader reader;
};

TEST(SimDevices, LaserDeliversPacedScansWithHeaders) {
  auto w = make_world();
  Params p("{}");
  auto laser = make_sim_laser(w, 0, p.reader);
  EXPECT_EQ(laser->driver_name(), "sim");
  laser->start();
  hal::LaserScan a, b;
  ASSERT_EQ(laser->read(a, 500ms), hal::ReadStatus::kOk);
  ASSERT_EQ(laser->read(b, 500ms), hal::ReadStatus::kOk);
  EXPECT_EQ(a.header.frame_id.view(), "laser_low");
  EXPECT_GT(b.header.seq, a.header.seq);
  // Stamps lie on the 40 Hz grid of simulated time.
  const double sa = w->sim_seconds(a.header.stamp), sb = w->sim_seconds(b.header.stamp);
  EXPECT_NEAR((sb - sa) * 40.0, static_cast<double>(b.header.seq - a.header.seq), 1e-6);
  EXPECT_LE(b.header.stamp, hal::Clock::now());  // never from the future
  EXPECT_EQ(a.ranges_m.size(), 1081u);
  EXPECT_NEAR(a.ranges_m[540], 2.75, 0.05);  // wall face at 2.95 m, laser 0.2 m ahead of the base
  EXPECT_EQ(laser->counters().samples, 2u);
  laser->stop();
  EXPECT_EQ(laser->read(a, 500ms), hal::ReadStatus::kTimeout);  // stopped: returns at once
}

TEST(SimDevices, StopWakesABlockedRead) {
  auto w = make_world();
  Params p("{failure: {mode: off}}");
  auto laser = make_sim_laser(w, 1, p.reader);
  laser->start();
  hal::ReadStatus st = hal::ReadStatus::kOk;
  std::thread t([&] {
    hal::LaserScan s;
    st = laser->read(s, std::chrono::seconds(60));
  });
  std::this_thread::sleep_for(50ms);
  laser->stop();
  t.join();  // would hang for 60 s if stop() did not wake it
  EXPECT_EQ(st, hal::ReadStatus::kTimeout);
}

TEST(SimDevices, OffTimesOut) {
  auto w = make_world();
  Params p("{failure: {mode: off}}");
  auto laser = make_sim_laser(w, 0, p.reader);
  laser->start();
  hal::LaserScan s;
  EXPECT_EQ(laser->read(s, 100ms), hal::ReadStatus::kTimeout);
  EXPECT_EQ(laser->counters().samples, 0u);
}

TEST(SimDevices, StuckRepeatsThePayloadWithFreshHeaders) {
  auto w = make_world();
  Params p("{failure: {mode: stuck}}");
  auto laser = make_sim_laser(w, 0, p.reader);
  laser->start();
  hal::LaserScan a, b;
  ASSERT_EQ(laser->read(a, 500ms), hal::ReadStatus::kOk);
  ASSERT_EQ(laser->read(b, 500ms), hal::ReadStatus::kOk);
  EXPECT_NE(a.header.seq, b.header.seq);
  EXPECT_EQ(0, std::memcmp(a.ranges_m.data(), b.ranges_m.data(), a.ranges_m.size() * sizeof(float)));
}

TEST(SimDevices, TruncatedIsAnErrorWithCounterAndHealth) {
  auto w = make_world();
  Params p("{failure: {mode: truncated}}");
  auto laser = make_sim_laser(w, 0, p.reader);
  laser->start();
  hal::LaserScan a;
  EXPECT_EQ(laser->read(a, 500ms), hal::ReadStatus::kError);
  EXPECT_EQ(laser->counters().errors, 1u);
  EXPECT_EQ(laser->health().state, hal::HealthState::kDegraded);
}

TEST(SimDevices, GarbageDiffersFromTheCleanScan) {
  auto w = make_world();
  Params p("{failure: {mode: garbage}}");
  auto laser = make_sim_laser(w, 0, p.reader);
  laser->start();
  hal::LaserScan g, clean;
  ASSERT_EQ(laser->read(g, 500ms), hal::ReadStatus::kOk);
  w->render_laser(g.header.stamp, 0, g.header.seq, clean);
  ASSERT_EQ(g.ranges_m.size(), clean.ranges_m.size());
  EXPECT_NE(0, std::memcmp(g.ranges_m.data(), clean.ranges_m.data(), g.ranges_m.size() * sizeof(float)));
}

TEST(SimDevices, LateSamplesArriveAfterTheirStamp) {
  auto w = make_world();
  Params p("{failure: {mode: late, late_s: 0.15}}");
  auto laser = make_sim_laser(w, 0, p.reader);
  laser->start();
  hal::LaserScan s;
  ASSERT_EQ(laser->read(s, 1000ms), hal::ReadStatus::kOk);
  EXPECT_GE(hal::Clock::now() - s.header.stamp, 150ms);
}

TEST(SimDevices, IntermittentDropsSamplesInTheOffPart) {
  auto w = make_world();
  Params p("{failure: {mode: intermittent, period_s: 0.1, off_fraction: 0.5}}");
  auto laser = make_sim_laser(w, 0, p.reader);
  laser->start();
  hal::LaserScan s;
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(laser->read(s, 1000ms), hal::ReadStatus::kOk);
    const double t = w->sim_seconds(s.header.stamp);
    EXPECT_GE(std::fmod(t, 0.1), 0.05 - 1e-9) << "sample in the off half of the cycle";
  }
}

TEST(SimDevices, CamerasRenderWithTheHeadAtTheImageStamp) {
  auto w = make_world();
  std::mutex m;
  std::vector<hal::Time> asked;
  HeadJointsAt head = [&](hal::Time t) {
    std::lock_guard<std::mutex> l(m);
    asked.push_back(t);
    return std::array<double, hal::kJointCount>{0.1, 0.0, 0.0};
  };
  Params p1("{}"), p2("{}");
  auto tof = make_sim_tof(w, head, p1.reader);
  auto colour = make_sim_colour(w, head, p2.reader);
  tof->start();
  colour->start();
  hal::TofFrame f;
  hal::ColourImage c;
  ASSERT_EQ(tof->read(f, 1000ms), hal::ReadStatus::kOk);
  ASSERT_EQ(colour->read(c, 1000ms), hal::ReadStatus::kOk);
  ASSERT_EQ(asked.size(), 2u);
  EXPECT_EQ(asked[0], f.header.stamp);
  EXPECT_EQ(asked[1], c.header.stamp);
  EXPECT_EQ(f.intrinsics.width, 176);
  EXPECT_EQ(f.depth_m.size(), 176u * 144u);
  EXPECT_EQ(c.bgr.size(), 640u * 480u * 3u);
}

TEST(SimDevices, OdometryAndBadParams) {
  auto w = make_world();
  Params p("{rate_hz: 100}");
  auto odo = make_sim_odometry(w, p.reader);
  odo->start();
  hal::Odometry o;
  ASSERT_EQ(odo->read(o, 500ms), hal::ReadStatus::kOk);
  EXPECT_EQ(o.header.frame_id.view(), "odom");
  Params bad("{failure: {mode: off, strat_s: 3}}");
  try {
    make_sim_laser(w, 0, bad.reader);
    FAIL() << "unknown key accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("failure.strat_s"), std::string::npos) << e.what();
  }
  Params bad_mode("{failure: {mode: exploded}}");
  EXPECT_THROW(make_sim_laser(w, 0, bad_mode.reader), config::ConfigError);
}

TEST(SimDevices, SensorProfilesFromConfig) {
  Params p("{laser_low: {fov_deg: 180, noise_sd_m: 0.02}, tof: {model: modern}, colour: {width: 320, height: 240}}");
  const SensorProfiles s = read_sensor_profiles(p.reader);
  p.reader.finish();
  EXPECT_DOUBLE_EQ(s.laser_low.fov_deg, 180);
  EXPECT_DOUBLE_EQ(s.laser_low.noise_sd_m, 0.02);
  EXPECT_DOUBLE_EQ(s.laser_high.fov_deg, 270);
  EXPECT_EQ(s.tof.width, 512);
  EXPECT_EQ(s.colour.width, 320);
}

}  // namespace
}  // namespace att::sim
