// Real recorded scans (Leigh et al.'s leg_tracker data, tests/data/laser) served by the
// SCIP emulator over TCP loopback, read back by the real hokuyo driver, and fed to the
// leg detector and the tracker: what comes out of the chain must be what the bag holds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/people/leg_detector.hpp"
#include "core/tracking/person_tracker.hpp"
#include "drivers/hokuyo/emulator_server.hpp"
#include "drivers/hokuyo/hokuyo_laser.hpp"
#include "drivers/replay/rosbag.hpp"
#include "tools/scip-emu/bag_source.hpp"
#include "tools/scip-emu/sim_source.hpp"

using namespace att;
using namespace std::chrono_literals;

namespace {
const std::string kBag = std::string(ATT_DATA_DIR) + "/laser/positive_7_extracted.bag";
const std::string kModel = std::string(ATT_SOURCE_ROOT) + "/config/models/legs.yaml";
}  // namespace

TEST(HokuyoReplayChain, RecordedScansSurviveTheWireAndGiveTheSameLegs) {
  auto scans = tools::load_bag_scans(kBag, "/training_scan");
  ASSERT_GT(scans->ranges_mm.size(), 50u);
  drivers::hokuyo::EmulatorServer server(
      [scans] { return std::make_unique<drivers::hokuyo::ScipEmulator>(scans->model, tools::bag_scan_source(scans)); });
  server.start_tcp();
  drivers::hokuyo::HokuyoParams p;
  p.intensities = false;
  drivers::hokuyo::HokuyoLaser laser(p, drivers::hokuyo::make_tcp_stream("127.0.0.1", server.port()));
  laser.configure();
  laser.start();

  const bool have_model = std::filesystem::exists(kModel);
  std::unique_ptr<core::people::LegDetector> detector;
  if (have_model) detector = std::make_unique<core::people::LegDetector>(core::people::LegDetectorParams{}, kModel);
  core::tracking::PersonTracker tracker;

  // The emulator starts at the bag's first scan for every connection; read 60 in order.
  hal::LaserScan s;
  std::size_t compared = 0, legs_direct = 0, legs_chain = 0;
  for (std::size_t k = 0; k < 60;) {
    const auto st = laser.read(s, 500ms);
    ASSERT_NE(st, hal::ReadStatus::kError) << laser.health().reason;
    if (st != hal::ReadStatus::kOk) continue;
    ASSERT_EQ(laser.counters().errors, 0u) << "after " << k << " scans: " << laser.health().reason;
    const auto& want = scans->ranges_mm[k];
    ASSERT_EQ(s.ranges_m.size(), want.size());
    EXPECT_NEAR(s.angle_min_rad, scans->angle_min_rad, 0.002);  // ARES is rounded to whole steps
    for (std::size_t i = 0; i < want.size(); ++i) {
      if (want[i] == 1) {
        ASSERT_TRUE(std::isinf(s.ranges_m[i])) << "beam " << i;
      } else {
        ASSERT_NEAR(s.ranges_m[i], want[i] / 1000.0, 1e-6) << "scan " << k << " beam " << i;
      }
    }
    ++compared;
    if (detector) {
      // the same scan straight from the bag, through the same detector
      hal::LaserScan direct = s;
      for (std::size_t i = 0; i < want.size(); ++i)
        direct.ranges_m[i] = want[i] == 1 ? std::numeric_limits<float>::infinity() : want[i] / 1000.f;
      const auto a = detector->detect(direct), b = detector->detect(s);
      legs_direct += a.size();
      legs_chain += b.size();
      tracker.update(s.header.stamp, Eigen::Isometry3d::Identity(), b, {});
    }
    ++k;
  }
  EXPECT_EQ(compared, 60u);
  EXPECT_EQ(laser.counters().errors, 0u);
  if (!have_model) GTEST_SKIP() << "no shipped leg model at " << kModel << ": compared ranges only";
  EXPECT_EQ(legs_chain, legs_direct);
  EXPECT_GT(legs_chain, 30u);      // positive_7 has people in every scan
  EXPECT_GT(tracker.size(), 0u);   // and the tracker made hypotheses of them
}

TEST(HokuyoSimChain, TheSimulatedScannerStreamsThroughTheRealDriver) {
  auto source = tools::sim_scan_source(std::string(ATT_SOURCE_ROOT) + "/config/scenarios/demo.yaml", 0);
  drivers::hokuyo::EmulatorServer server(
      [source] { return std::make_unique<drivers::hokuyo::ScipEmulator>(drivers::hokuyo::emulator_model("utm30lx"), source); });
  server.start_tcp();
  drivers::hokuyo::HokuyoLaser laser(drivers::hokuyo::HokuyoParams{},
                                     drivers::hokuyo::make_tcp_stream("127.0.0.1", server.port()));
  laser.configure();
  laser.start();
  hal::LaserScan s;
  int ok = 0;
  for (int i = 0; i < 40 && ok < 10; ++i) ok += laser.read(s, 500ms) == hal::ReadStatus::kOk;
  ASSERT_EQ(ok, 10);
  ASSERT_EQ(s.ranges_m.size(), 1081u);
  std::size_t finite = 0;
  for (float r : s.ranges_m) finite += std::isfinite(r) && r > 0.1f && r < 30.f;
  EXPECT_GT(finite, 900u);  // the demo room's walls are all around the robot
}
