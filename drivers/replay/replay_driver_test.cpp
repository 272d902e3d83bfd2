#include "drivers/replay/replay_driver.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

namespace att::drivers::replay {
namespace {

const std::string kData = std::string(ATT_DATA_DIR) + "/laser/";
using namespace std::chrono_literals;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("att_replay_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// 20 scans at 10 Hz and 40 odometry messages at 20 Hz starting at t = 1000.05 s.
std::string write_fixture() {
  const std::string p = temp_path("fixture.bag");
  BagWriter w(p);
  const auto scan = w.add_connection("/scan", "sensor_msgs/LaserScan", kLaserScanMd5);
  const auto odom = w.add_connection("/odom", "nav_msgs/Odometry", kOdometryMd5);
  std::vector<std::uint8_t> buf;
  for (std::uint32_t i = 0; i < 40; ++i) {
    const RosTime tt{1000 + (50000000u + i * 50000000u) / 1000000000u, (50000000u + i * 50000000u) % 1000000000u};
    RosOdometry o;
    o.header.seq = i;
    o.header.stamp = tt;
    o.pose.position.x() = 0.1 * i;
    serialize(o, buf);
    w.write(odom, tt, buf);
    if (i % 2 == 1) {
      RosLaserScan s;
      s.header.seq = i / 2;
      s.header.stamp = tt;
      s.header.frame_id = "laser";
      s.angle_min = -1.f;
      s.angle_increment = 0.01f;
      s.range_max = 10.f;
      s.ranges.assign(201, 2.f);
      serialize(s, buf);
      w.write(scan, tt, buf);
    }
  }
  w.close();
  return p;
}

TEST(ReplayDriver, RealBagAsFastAsPossibleEndsWithKEnd) {
  ReplayOptions o;
  o.bag_path = kData + "negative_2.bag";
  o.topic = "/rear_scan";
  o.rate = 0;
  ReplayLaserScanner d(o);
  d.configure();
  d.start();
  hal::LaserScan s;
  int n = 0;
  hal::Time prev{};
  hal::ReadStatus st;
  while ((st = d.read(s, 100ms)) == hal::ReadStatus::kOk) {
    EXPECT_EQ(s.ranges_m.size(), 768u);
    EXPECT_EQ(s.header.frame_id.view(), "rear_laser");
    if (n > 0) {
      EXPECT_GT(s.header.stamp, prev);
    }
    prev = s.header.stamp;
    ++n;
  }
  EXPECT_EQ(st, hal::ReadStatus::kEnd);
  EXPECT_EQ(n, 435);
  EXPECT_EQ(d.counters().samples, 435u);
  EXPECT_EQ(d.health().state, hal::HealthState::kOk);
  // Recorded time map: the stamp is the header stamp in ns on the hal clock.
  EXPECT_NEAR(hal::to_seconds(prev), 1394219562.0, 2.0);
  d.stop();
}

TEST(ReplayDriver, PacedStampsFollowTheTimeMap) {
  const std::string p = write_fixture();
  ReplayOptions o;
  o.bag_path = p;
  o.rate = 20.0;  // 20x: the 2 s fixture plays in ~0.1 s
  ReplayLaserScanner laser(o);
  ReplayOdometry odom(o);
  laser.configure();  // topic "" -> the only LaserScan topic
  odom.configure();
  const hal::Time before = hal::Clock::now();
  laser.start();
  odom.start();
  std::vector<hal::Time> scan_t, odom_t;
  hal::LaserScan s;
  hal::Odometry od;
  for (;;) {
    const auto st = laser.read(s, 50ms);
    if (st == hal::ReadStatus::kEnd) break;
    if (st == hal::ReadStatus::kOk) {
      scan_t.push_back(s.header.stamp);
      EXPECT_LE(s.header.stamp, hal::Clock::now());  // never released early
    }
  }
  for (;;) {
    const auto st = odom.read(od, 50ms);
    if (st == hal::ReadStatus::kEnd) break;
    if (st == hal::ReadStatus::kOk) odom_t.push_back(od.header.stamp);
  }
  ASSERT_EQ(scan_t.size(), 20u);
  ASSERT_EQ(odom_t.size(), 40u);
  EXPECT_DOUBLE_EQ(od.x_m, 0.1 * 39);
  EXPECT_GE(odom_t.front(), before);
  // Shared origin: odom message 1 and scan 0 have the same recorded stamp.
  EXPECT_EQ(odom_t[1], scan_t[0]);
  // 0.1 s recorded between scans = 5 ms at 20x.
  for (std::size_t i = 1; i < scan_t.size(); ++i)
    EXPECT_NEAR(hal::to_seconds(scan_t[i] - scan_t[i - 1]), 0.005, 1e-6);
  std::filesystem::remove(p);
}

TEST(ReplayDriver, StopWakesABlockedRead) {
  const std::string p = write_fixture();
  ReplayOptions o;
  o.bag_path = p;
  o.rate = 0.001;  // the second message would come after ~50 s
  ReplayOdometry d(o);
  d.configure();
  d.start();
  hal::Odometry od;
  EXPECT_EQ(d.read(od, 1s), hal::ReadStatus::kOk);
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    d.stop();
  });
  const auto t0 = hal::Clock::now();
  EXPECT_EQ(d.read(od, 10s), hal::ReadStatus::kTimeout);
  EXPECT_LT(hal::Clock::now() - t0, 5s);
  t.join();
  std::filesystem::remove(p);
}

TEST(ReplayDriver, ConfigErrorsAreClear) {
  const std::string p = write_fixture();
  {
    ReplayOptions o;
    o.bag_path = p;
    o.topic = "/odom";
    ReplayLaserScanner d(o);
    try {
      d.configure();
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("nav_msgs/Odometry, not sensor_msgs/LaserScan"), std::string::npos)
          << e.what();
    }
  }
  {
    ReplayOptions o;
    o.bag_path = kData + "negative_2.bag";
    ReplayLaserScanner d(o);
    EXPECT_THROW(d.configure(), std::runtime_error);  // three scan topics: must choose
  }
  {
    ReplayOptions o;
    o.bag_path = "/nonexistent.bag";
    ReplayOdometry d(o);
    EXPECT_THROW(d.configure(), std::runtime_error);
    EXPECT_EQ(d.health().state, hal::HealthState::kFailed);
  }
  std::filesystem::remove(p);
}

TEST(ReplayDriver, FactoryReadsConfig) {
  const YAML::Node n = YAML::Load("{bag: " + kData + "negative_2.bag, topic: /left_scan, rate: 0, time: recorded}");
  config::Reader r(n, "test.yaml");
  auto d = make_replay_laser_scanner(r);
  r.finish();
  d->start();
  hal::LaserScan s;
  EXPECT_EQ(d->read(s, 100ms), hal::ReadStatus::kOk);
  EXPECT_EQ(s.header.frame_id.view(), "left_laser");
  EXPECT_EQ(d->driver_name(), "replay");

  const YAML::Node bad = YAML::Load("{topic: /left_scan}");
  config::Reader rb(bad, "test.yaml");
  EXPECT_THROW(make_replay_laser_scanner(rb), config::ConfigError);
}

}  // namespace
}  // namespace att::drivers::replay
