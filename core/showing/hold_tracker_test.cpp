#include "core/showing/hold_tracker.hpp"

#include <gtest/gtest.h>

#include <random>

namespace att::core::showing {
namespace {

constexpr double kDt = 1.0 / 30;

hal::Time at(int frame) { return hal::time_from_seconds(100.0 + frame * kDt); }

TEST(ShowingHold, FiresOnceAfterTheHoldTime) {
  TrackParams p;
  HoldTracker h(p);
  std::mt19937 rng(1);
  std::normal_distribution<double> N(0, 0.004);
  int fired_frame = -1, fired = 0;
  for (int k = 0; k < 90; ++k) {  // 3 s held still with 4 mm jitter
    const Eigen::Vector3d z(1.0 + N(rng), 0.1 + N(rng), 1.2 + N(rng));
    if (h.update(at(k), z) == HoldTracker::Event::kHoldStarted) {
      if (fired_frame < 0) fired_frame = k;
      ++fired;
    }
  }
  EXPECT_EQ(fired, 1);
  ASSERT_GT(fired_frame, 0);
  // Not before the hold time has passed, and not much later than it.
  EXPECT_GE(fired_frame * kDt, p.hold_time_s);
  EXPECT_LE(fired_frame * kDt, p.hold_time_s + 0.5);
  EXPECT_GT(h.held_s(), 2.0);
}

TEST(ShowingHold, DoesNotFireWhileMoving) {
  HoldTracker h;
  for (int k = 0; k < 120; ++k) {  // 0.3 m/s sideways, 4 s
    const Eigen::Vector3d z(1.0, -0.6 + 0.3 * k * kDt, 1.2);
    EXPECT_EQ(h.update(at(k), z), HoldTracker::Event::kNone) << k;
  }
  EXPECT_TRUE(h.tracking());
  EXPECT_FALSE(h.holding());
  EXPECT_NEAR(h.speed(), 0.3, 0.05);
}

TEST(ShowingHold, MoveThenHoldFiresAfterTheStop) {
  TrackParams p;
  HoldTracker h(p);
  int fired_frame = -1;
  for (int k = 0; k < 120; ++k) {
    const double t = k * kDt;
    const double x = t < 1.0 ? 0.4 * t : 0.4;  // raise for 1 s, then hold
    if (h.update(at(k), Eigen::Vector3d(1.0, x, 1.2)) == HoldTracker::Event::kHoldStarted && fired_frame < 0)
      fired_frame = k;
  }
  ASSERT_GT(fired_frame, 0);
  // The window must be (almost) free of the motion: not before ~0.6 of the hold time after the stop.
  EXPECT_GE(fired_frame * kDt, 1.0 + 0.6 * p.hold_time_s);
  EXPECT_LE(fired_frame * kDt, 1.0 + p.hold_time_s + 0.5);
}

// The simulator's small objects: the cluster centre jumps by ~3.6 cm in a third of the
// frames (the forearm joins the front layer). The Kalman speed spikes above the hold
// speed on every jump; the windowed hold must still fire.
TEST(ShowingHold, CentreJumpsDoNotBreakTheHold) {
  TrackParams p;
  HoldTracker h(p);
  std::mt19937 rng(3);
  std::bernoulli_distribution flip(0.3);
  std::normal_distribution<double> N(0, 0.002);
  int fired_frame = -1;
  for (int k = 0; k < 90; ++k) {
    Eigen::Vector3d z(0.80 + N(rng), 0.0 + N(rng), 1.19 + N(rng));
    if (flip(rng)) z += Eigen::Vector3d(-0.03, 0.016, 0.011);
    if (h.update(at(k), z) == HoldTracker::Event::kHoldStarted && fired_frame < 0) fired_frame = k;
  }
  ASSERT_GT(fired_frame, 0);
  EXPECT_LE(fired_frame * kDt, p.hold_time_s + 0.5);
  EXPECT_TRUE(h.holding());
}

// A slow drift faster than the hold speed is no hold, even though every step is small.
TEST(ShowingHold, SlowDriftIsNoHold) {
  HoldTracker h;
  for (int k = 0; k < 90; ++k)
    EXPECT_EQ(h.update(at(k), Eigen::Vector3d(1.0, 0.2 * k * kDt, 1.2)), HoldTracker::Event::kNone) << k;
}

TEST(ShowingHold, LostTrackRearmsAndGateRejectsJumps) {
  TrackParams p;
  HoldTracker h(p);
  int fired = 0, k = 0;
  for (; k < 45; ++k) fired += h.update(at(k), Eigen::Vector3d(1, 0, 1.2)) == HoldTracker::Event::kHoldStarted;
  EXPECT_EQ(fired, 1);
  // A far-away measurement is not associated; the track survives briefly, then is lost.
  h.update(at(k++), Eigen::Vector3d(1, 1.0, 1.2));
  EXPECT_TRUE(h.tracking());
  EXPECT_NEAR(h.position().y(), 0.0, 0.01);
  for (int j = 0; j < 30; ++j) h.update(at(k++), std::nullopt);
  EXPECT_FALSE(h.tracking());
  for (int j = 0; j < 45; ++j) fired += h.update(at(k++), Eigen::Vector3d(1, 0, 1.2)) == HoldTracker::Event::kHoldStarted;
  EXPECT_EQ(fired, 2);
}

}  // namespace
}  // namespace att::core::showing
