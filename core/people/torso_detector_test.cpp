#include "core/people/torso_detector.hpp"

#include <gtest/gtest.h>

#include "core/people/synthetic_scan.hpp"

namespace att::core::people {
namespace {

Detections run(const synth::World& w, unsigned seed = 3, double noise = 0.005) {
  return TorsoDetector{}.detect(synth::render_utm30(w, noise, seed));
}

TEST(TorsoDetector, DetectsEllipticalTorso) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    synth::World w;
    // 0.4 m wide (across the line of sight) x 0.25 m deep, 2 m ahead.
    w.ellipses.push_back({{2.0, 0.0}, 0.125, 0.2, 0.0});
    const auto d = run(w, seed);
    ASSERT_EQ(d.size(), 1u) << "seed " << seed;
    EXPECT_EQ(d[0].kind, Detection::Kind::kTorso);
    EXPECT_NEAR(d[0].position_m.x(), 2.0, 0.08);
    EXPECT_NEAR(d[0].position_m.y(), 0.0, 0.03);
    EXPECT_GT(d[0].confidence, 0.0);
  }
}

TEST(TorsoDetector, DetectsTorsoToTheSideAndTurned) {
  synth::World w;
  w.ellipses.push_back({{1.0, 1.5}, 0.2, 0.125, 0.7});
  const auto d = run(w);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].position_m.x(), 1.0, 0.12);
  EXPECT_NEAR(d[0].position_m.y(), 1.5, 0.12);
}

TEST(TorsoDetector, RejectsWall) {
  synth::World w;
  w.lines.push_back({{2, -0.2}, {2, 0.2}});  // a 0.4 m wide flat panel
  EXPECT_TRUE(run(w).empty());
  synth::World w2;
  w2.lines.push_back({{3, -4}, {3, 4}});
  EXPECT_TRUE(run(w2).empty());
}

TEST(TorsoDetector, RejectsBoxCorner) {
  // A 0.3 x 0.3 m box turned 45 deg: the scanner sees a corner pointing at it.
  synth::World w;
  const Eigen::Vector2d c(2.0, 0.0);
  const double h = 0.3 / std::sqrt(2.0);
  const Eigen::Vector2d front = c + Eigen::Vector2d(-h, 0), left = c + Eigen::Vector2d(0, h),
                        right = c + Eigen::Vector2d(0, -h), back = c + Eigen::Vector2d(h, 0);
  w.lines.push_back({front, left});
  w.lines.push_back({front, right});
  w.lines.push_back({left, back});
  w.lines.push_back({right, back});
  for (unsigned seed = 1; seed <= 5; ++seed) EXPECT_TRUE(run(w, seed).empty()) << "seed " << seed;
}

TEST(TorsoDetector, CornerTestIsWhatRejectsCorners) {
  // Without the two-line test the same corner passes every other check: the test above
  // is not passing by accident.
  synth::World w;
  const Eigen::Vector2d c(2.0, 0.0);
  const double h = 0.3 / std::sqrt(2.0);
  const Eigen::Vector2d f = c + Eigen::Vector2d(-h, 0), l = c + Eigen::Vector2d(0, h), r = c + Eigen::Vector2d(0, -h),
                        b = c + Eigen::Vector2d(h, 0);
  w.lines = {{f, l}, {f, r}, {l, b}, {r, b}};
  TorsoDetectorParams p;
  p.min_corner_rms_m = 0.0;
  EXPECT_EQ(TorsoDetector(p).detect(synth::render_utm30(w, 0.005, 1)).size(), 1u);
}

TEST(TorsoDetector, RejectsThinChairLeg) {
  synth::World w;
  w.circles.push_back({{1.5, 0.2}, 0.02});
  w.circles.push_back({{1.5, -0.2}, 0.02});
  EXPECT_TRUE(run(w).empty());
}

TEST(TorsoDetector, RejectsConcaveArc) {
  // Inside of a round pillar niche: the arc bulges away from the sensor.
  synth::World w;
  const double kPi = 3.14159265358979323846;
  const Eigen::Vector2d c(1.7, 0.0);
  const double r = 0.3;
  for (int i = 0; i < 12; ++i) {
    const double a0 = -kPi / 3 + i * (2 * kPi / 3) / 12, a1 = a0 + (2 * kPi / 3) / 12;
    w.lines.push_back({c + r * Eigen::Vector2d(std::cos(a0), std::sin(a0)), c + r * Eigen::Vector2d(std::cos(a1), std::sin(a1))});
  }
  EXPECT_TRUE(run(w).empty());
}

// A chair's back rest seen by the torso laser at 80 cm: a 0.45 m wide, 3 cm thick flat
// board (drivers/sim/scenario.cpp chairs), with a wall behind, at any range and turn.
// Its width is a torso's; only its flatness tells it apart.
TEST(TorsoDetector, RejectsChairBackRest) {
  int detections = 0, scans = 0;
  for (double range : {1.5, 2.5, 3.5, 5.0}) {
    for (double yaw_deg : {0.0, 20.0, 40.0, 60.0}) {
      for (unsigned seed = 1; seed <= 10; ++seed) {
        synth::World w;
        const double yaw = yaw_deg * 3.14159265358979323846 / 180.0;
        const Eigen::Vector2d c(range, 0.3);
        const Eigen::Vector2d u(-std::sin(yaw), std::cos(yaw)), v(std::cos(yaw), std::sin(yaw));
        const Eigen::Vector2d a = c - 0.225 * u - 0.015 * v, b = c + 0.225 * u - 0.015 * v;
        const Eigen::Vector2d a2 = a + 0.03 * v, b2 = b + 0.03 * v;
        w.lines = {{a, b}, {a2, b2}, {a, a2}, {b, b2}, {{range + 1.5, -4}, {range + 1.5, 4}}};
        detections += static_cast<int>(TorsoDetector{}.detect(synth::render_utm30(w, 0.01, seed)).size());
        ++scans;
      }
    }
  }
  EXPECT_EQ(detections, 0) << "of " << scans << " scans";
}

}  // namespace
}  // namespace att::core::people
