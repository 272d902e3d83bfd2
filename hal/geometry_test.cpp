#include "hal/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace att::hal;

TEST(Geometry, OpticalFrameLooksAlongBodyX) {
  const Eigen::Vector3d z_optical(0, 0, 1);
  EXPECT_TRUE((optical_to_body() * z_optical).isApprox(Eigen::Vector3d(1, 0, 0)));
  // optical x (right) is body -y, optical y (down) is body -z
  EXPECT_TRUE((optical_to_body().linear() * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE((optical_to_body().linear() * Eigen::Vector3d(0, 1, 0)).isApprox(Eigen::Vector3d(0, 0, -1)));
}

TEST(Geometry, PanTurnsTheCameraLeft) {
  RobotGeometry g;
  const auto straight = g.base_to_colour_optical({0, 0, 0});
  const auto left = g.base_to_colour_optical({0, M_PI / 2, 0});
  EXPECT_NEAR((straight.linear() * Eigen::Vector3d::UnitZ()).x(), 1.0, 1e-9);
  EXPECT_NEAR((left.linear() * Eigen::Vector3d::UnitZ()).y(), 1.0, 1e-9);
  // torso yaw and neck pan add up
  const auto both = g.base_to_colour_optical({M_PI / 4, M_PI / 4, 0});
  EXPECT_NEAR((both.linear() * Eigen::Vector3d::UnitZ()).y(), 1.0, 1e-9);
  // positive tilt (rotation about +y) looks down
  const auto down = g.base_to_colour_optical({0, 0, 0.3});
  EXPECT_LT((down.linear() * Eigen::Vector3d::UnitZ()).z(), -0.2);
}

TEST(JointHistory, InterpolatesBetweenSamples) {
  JointHistory h;
  EXPECT_FALSE(h.at(Time{}).has_value());
  JointStates a, b;
  a.header.stamp = time_from_seconds(1.0);
  a.position_rad = {0.0, 1.0, -1.0};
  b.header.stamp = time_from_seconds(2.0);
  b.position_rad = {1.0, 3.0, -1.0};
  h.push(a);
  h.push(b);
  auto q = h.at(time_from_seconds(1.25));
  ASSERT_TRUE(q);
  EXPECT_NEAR((*q)[0], 0.25, 1e-9);
  EXPECT_NEAR((*q)[1], 1.5, 1e-9);
  EXPECT_NEAR((*h.at(time_from_seconds(0.0)))[0], 0.0, 1e-12);  // clamps to oldest
  EXPECT_NEAR((*h.at(time_from_seconds(9.0)))[1], 3.0, 1e-12);  // clamps to newest
}

TEST(JointHistory, WrapsAroundItsRing) {
  JointHistory h;
  for (std::size_t i = 0; i < JointHistory::kCapacity * 2 + 3; ++i) {
    JointStates s;
    s.header.stamp = time_from_seconds(static_cast<double>(i));
    s.position_rad = {static_cast<double>(i), 0, 0};
    h.push(s);
  }
  EXPECT_NEAR((*h.at(time_from_seconds(1000.5)))[0], 1000.5, 1e-9);
  EXPECT_NEAR(h.latest()->position_rad[0], JointHistory::kCapacity * 2 + 2, 1e-9);
}
