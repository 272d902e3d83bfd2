// The stale threshold's period estimate (daemon/stages/driver.hpp).
#include "daemon/stages/driver.hpp"

#include <gtest/gtest.h>

namespace att::daemon {
namespace {

TEST(PeriodEstimate, UnknownUntilEnoughSamples) {
  PeriodEstimate p;
  for (int i = 0; i < PeriodEstimate::kMinSamples - 1; ++i) p.add(0.025);
  EXPECT_EQ(p.known(), 0.0);
  p.add(0.025);
  EXPECT_DOUBLE_EQ(p.known(), 0.025);
}

TEST(PeriodEstimate, GapsAndClockJumpsDoNotMoveIt) {
  PeriodEstimate p;
  for (int i = 0; i < 200; ++i) {
    p.add(0.025 + ((i % 5) - 2) * 0.001);  // +-2 ms of jitter
    if (i % 40 == 0) p.add(3.0);            // a device fault: 3 s without a sample
    if (i % 50 == 0) p.add(-5.0);           // the sensor's clock jumped back
  }
  EXPECT_NEAR(p.known(), 0.025, 0.0011);
}

TEST(PeriodEstimate, OccasionalBurstsDoNotRatchetItDown) {
  // two samples in three stamped a millisecond after the one before: a mean that kept
  // short intervals and left out long ones fell to a few ms and stayed there
  PeriodEstimate p;
  for (int i = 0; i < 300; ++i) p.add(i % 3 == 2 ? 0.001 : 0.025);
  EXPECT_DOUBLE_EQ(p.known(), 0.025);
}

TEST(PeriodEstimate, FollowsADeviceThatSlowsDown) {
  // a camera reconfigured from 40 to 10 Hz: every new interval is 4 periods, which the
  // old estimate left out as a gap for ever (and then called every frame late)
  PeriodEstimate p;
  for (int i = 0; i < 100; ++i) p.add(0.025);
  for (int i = 0; i < PeriodEstimate::kWindow / 2 + 1; ++i) p.add(0.1);
  EXPECT_DOUBLE_EQ(p.known(), 0.1);
}

TEST(StaleThreshold, IsTheShorterOfTheFixedLimitAndThePeriods) {
  DriverParams dp;
  dp.stale_after_ms.store(500);
  dp.stale_after_periods.store(1.5);
  PeriodEstimate p;
  EXPECT_EQ(stale_threshold(dp, p), std::chrono::milliseconds(500));  // period not known yet
  for (int i = 0; i < 40; ++i) p.add(0.025);
  EXPECT_NEAR(std::chrono::duration<double>(stale_threshold(dp, p)).count(), 0.0375, 1e-6);
  PeriodEstimate fast;
  for (int i = 0; i < 40; ++i) fast.add(0.001);
  EXPECT_EQ(stale_threshold(dp, fast), std::chrono::milliseconds(5));  // never below 5 ms
}

}  // namespace
}  // namespace att::daemon
