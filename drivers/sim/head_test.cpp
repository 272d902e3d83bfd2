#include "drivers/sim/head.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace att::sim {
namespace {

std::array<hal::JointLimits, hal::kJointCount> limits() {
  std::array<hal::JointLimits, hal::kJointCount> l{};
  l[0] = {-1.0, 1.0, 0.5, 1.0};
  l[1] = {-1.5, 1.5, 2.0, 6.0};
  l[2] = {-0.5, 0.5, 2.0, 6.0};
  return l;
}

hal::JointCommand cmd(double a, double b, double c) {
  hal::JointCommand k;
  k.target_rad = {a, b, c};
  return k;
}

TEST(SimHead, ReachesTargetsWithTrapezoidalProfile) {
  SimHead h(limits());
  h.command(cmd(0.8, -1.0, 0.3));
  double vmax = 0, prev_v = 0, amax = 0;
  const double dt = 0.01;
  for (int i = 0; i < 400; ++i) {
    h.step(dt);
    vmax = std::max(vmax, std::abs(h.velocities()[0]));
    amax = std::max(amax, std::abs(h.velocities()[0] - prev_v) / dt);
    prev_v = h.velocities()[0];
  }
  EXPECT_NEAR(h.positions()[0], 0.8, 1e-6);
  EXPECT_NEAR(h.positions()[1], -1.0, 1e-6);
  EXPECT_NEAR(h.positions()[2], 0.3, 1e-6);
  EXPECT_LE(vmax, 0.5 + 1e-9);
  EXPECT_GT(vmax, 0.45);  // reaches cruise speed on a 0.8 rad move
  EXPECT_LE(amax, 1.0 + 1e-6);
  EXPECT_EQ(h.velocities()[0], 0.0);
}

TEST(SimHead, ClampsToLimitsAndHonoursVelocityOverride) {
  SimHead h(limits());
  hal::JointCommand c = cmd(5, -5, 5);
  c.max_velocity_rad_s = {0.1, 0, 100};
  h.command(c);
  h.step(1.0);
  EXPECT_LE(h.positions()[0], 0.1 + 1e-9);  // 0.1 rad/s for 1 s
  h.step(30.0);
  EXPECT_NEAR(h.positions()[0], 1.0, 1e-9);
  EXPECT_NEAR(h.positions()[1], -1.5, 1e-9);
  EXPECT_NEAR(h.positions()[2], 0.5, 1e-9);
}

TEST(SimHead, HoldDeceleratesAndStops) {
  SimHead h(limits());
  h.command(cmd(0, 1.5, 0));
  h.step(0.3);
  const double v = h.velocities()[1];
  EXPECT_GT(v, 1.0);
  hal::JointCommand hold;
  hold.hold = true;
  h.command(hold);
  h.step(0.05);
  EXPECT_LT(h.velocities()[1], v);
  h.step(1.0);
  EXPECT_EQ(h.velocities()[1], 0.0);
  const double p = h.positions()[1];
  h.step(1.0);
  EXPECT_EQ(h.positions()[1], p);
  EXPECT_LT(p, 1.5);
}

TEST(SimHead, StatesCarryTheHeader) {
  SimHead h(limits(), {0.2, 0, 0});
  const hal::JointStates s = h.states(hal::time_from_seconds(3), 7);
  EXPECT_EQ(s.header.seq, 7u);
  EXPECT_DOUBLE_EQ(s.position_rad[0], 0.2);
  EXPECT_TRUE(s.valid[2]);
}

}  // namespace
}  // namespace att::sim
