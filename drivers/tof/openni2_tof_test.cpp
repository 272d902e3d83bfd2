// The OpenNI2 driver against OpenNI2's own "Dummy" device (shipped in Debian's
// libopenni2-0 as libDummyDevice.so), and against no device at all.
#include "drivers/tof/openni2_tof.hpp"

#include <gtest/gtest.h>

using namespace att::drivers::tof;
using namespace std::chrono_literals;

TEST(OpenNi2Tof, StreamsFromTheDummyDevice) {
  OpenNi2Params p;
  p.uri = "Dummy";
  p.width = 320;
  p.height = 240;
  OpenNi2Tof cam(p);
  try {
    cam.configure();
  } catch (const std::exception& e) {
    // only a missing Dummy driver is a reason to skip; anything else is a failure
    if (std::string(e.what()).find("cannot open Dummy") != std::string::npos) GTEST_SKIP() << e.what();
    FAIL() << e.what();
  }
  // the Dummy device has no IR sensor: amplitude is empty and health says so
  EXPECT_EQ(cam.health().state, att::hal::HealthState::kDegraded);
  att::hal::TofFrame f;
  int ok = 0;
  att::hal::Time last{};
  for (int i = 0; i < 4; ++i) {
    if (cam.read(f, 1s) != att::hal::ReadStatus::kOk) continue;
    ++ok;
    EXPECT_GT(f.header.stamp, last);  // device clock mapped, monotonic
    last = f.header.stamp;
  }
  EXPECT_EQ(ok, 4);
  EXPECT_EQ(f.intrinsics.width, 320);
  EXPECT_EQ(f.depth_m.size(), 320u * 240u);
  EXPECT_NEAR(f.intrinsics.fx, 160.0 / std::tan(29.0 * M_PI / 180.0), 1e-6);  // configured fallback fov
  EXPECT_LE(att::hal::Clock::now() - f.header.stamp, 1s);
  EXPECT_EQ(cam.counters().samples, 4u);
}

TEST(OpenNi2Tof, NoDeviceIsAClearErrorAndReadRetries) {
  OpenNi2Params p;
  p.uri = "/nonexistent/recording.oni";
  OpenNi2Tof cam(p);
  try {
    cam.configure();
    FAIL() << "configure() should throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open /nonexistent/recording.oni"), std::string::npos) << e.what();
  }
  EXPECT_EQ(cam.health().state, att::hal::HealthState::kFailed);
  att::hal::TofFrame f;
  EXPECT_EQ(cam.read(f, 50ms), att::hal::ReadStatus::kError);  // first retry fails
  EXPECT_EQ(cam.read(f, 50ms), att::hal::ReadStatus::kTimeout);  // then it backs off
  EXPECT_EQ(cam.counters().reconnects, 1u);
}
