#include "core/pointing/types.hpp"

#include <gtest/gtest.h>

namespace att::core::pointing {
namespace {

TEST(MatchTarget, PicksNearestTargetInFront) {
  const Ray ray{{0, 0, 1.5}, Eigen::Vector3d(1, 0, 0)};
  const std::vector<Target> targets = {
      {"behind", {-2.0, 0.0, 1.5}},   // on the line, but behind the person
      {"far_off", {3.0, 1.5, 1.5}},
      {"near", {3.0, 0.3, 1.5}},
      {"nearer", {2.0, 0.0, 1.3}},
  };
  const TargetMatch m = match_target(ray, targets, 1.0);
  EXPECT_EQ(m.name, "nearer");
  EXPECT_NEAR(m.distance_m, 0.2, 1e-9);
  EXPECT_NEAR(m.angle_rad, std::atan2(0.2, 2.0), 1e-9);
}

TEST(MatchTarget, NoTargetWhenTooFarOrAllBehind) {
  const Ray ray{{0, 0, 1.5}, Eigen::Vector3d(1, 0, 0)};
  const TargetMatch far = match_target(ray, {{"a", {2.0, 2.0, 1.5}}}, 1.0);
  EXPECT_FALSE(far.found());
  EXPECT_NEAR(far.distance_m, 2.0, 1e-9);
  EXPECT_FALSE(match_target(ray, {{"b", {-1.0, 0.0, 1.5}}}, 1.0).found());
  EXPECT_FALSE(match_target(ray, {}, 1.0).found());
}

TEST(RayPointError, DistanceAndAngle) {
  const Ray ray{{1, 1, 1}, Eigen::Vector3d(0, 0, 1)};
  double d = 0, a = 0;
  ray_point_error(ray, {2, 1, 2}, d, a);
  EXPECT_NEAR(d, 1.0, 1e-12);
  EXPECT_NEAR(a, M_PI / 4, 1e-12);
}

}  // namespace
}  // namespace att::core::pointing
