#include "core/showing/segmentation.hpp"

#include <gtest/gtest.h>

#include "core/showing/synthetic.hpp"

namespace att::core::showing {
namespace {

using synthetic::camera_pose;
using synthetic::person_with_object;
using synthetic::render;

TEST(ShowingSegmentation, FitBoxRecoversAPlanarRectangle) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 60; ++j) pts.emplace_back(0.2f * i / 40.f, 0.3f * j / 60.f, 1.0f);
  const OrientedBox b = fit_box(pts);
  EXPECT_NEAR(b.extents_m[0], 0.3, 0.02);
  EXPECT_NEAR(b.extents_m[1], 0.2, 0.02);
  EXPECT_NEAR(b.extents_m[2], 0.0, 0.005);
  EXPECT_NEAR(b.centre.x(), 0.1, 0.01);
  EXPECT_NEAR(b.centre.y(), 0.15, 0.01);
  EXPECT_NEAR(std::abs(b.axes.col(0).y()), 1.0, 1e-3);  // largest axis along y
}

TEST(ShowingSegmentation, BoxHeldInFrontOfBodyIsTheCandidate) {
  hal::TofFrame f;
  // cereal box 0.19 x 0.28 x 0.07, 0.4 m in front of a torso at 1.4 m, wall at 2.6 m
  const Eigen::Vector3d centre(0.02, 0.13, 1.0), size(0.19, 0.28, 0.07);  // inside the 34.6 deg vfov
  render(person_with_object(1.4, 2.6, centre, size), 1.4, 0.004, 7, f);
  Segmenter seg;
  const auto T = camera_pose(1.4);
  const Cluster* c = seg.candidate(f, T, std::nullopt);
  ASSERT_NE(c, nullptr);
  // The visible surface of the box: height 0.28, width 0.19 (plus a bit of forearm).
  EXPECT_NEAR(c->box.extents_m[0], 0.28, 0.03);
  EXPECT_NEAR(c->box.extents_m[1], 0.19, 0.04);
  EXPECT_LT(c->box.extents_m[2], 0.06);
  EXPECT_NEAR(c->centroid.x(), centre.x(), 0.04);
  EXPECT_NEAR(c->centroid.y(), centre.y(), 0.04);
  EXPECT_NEAR(c->centroid.z(), 1.0, 0.04);
  // odom: 1 m ahead, at 1.4 - 0.13 = 1.27 m height
  EXPECT_NEAR(c->centroid_odom.x(), 1.0, 0.04);
  EXPECT_NEAR(c->centroid_odom.z(), 1.27, 0.04);
}

TEST(ShowingSegmentation, WithTheHeadKnownTheFaceIsNotACandidate) {
  hal::TofFrame f;
  render(person_with_object(1.3, 2.6, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), /*with_object=*/false), 1.4, 0.003, 3, f);
  Segmenter seg;
  const auto T = camera_pose(1.4);
  const Eigen::Vector3d head_odom(1.4, 0, 1.63);
  EXPECT_EQ(seg.candidate(f, T, head_odom), nullptr);
  // The torso is too large; without the head, the face may be taken (the paper's rule:
  // closest cluster of object size), which is why the pipeline is given the head.
  seg.segment(f, T);
  bool torso_rejected_by_size = false;
  for (std::size_t i = 0; i < seg.clusters().size(); ++i)
    if (seg.clusters()[i].box.extents_m[0] > 0.5 && seg.why_rejected(i, T, head_odom) == Reject::kSize)
      torso_rejected_by_size = true;
  EXPECT_TRUE(torso_rejected_by_size);
}

TEST(ShowingSegmentation, SizeFilterDropsTooSmallAndTooLargeObjects) {
  const auto T = camera_pose(1.4);
  const Eigen::Vector3d head_odom(1.5, 0, 1.63);
  Segmenter seg;
  hal::TofFrame f;
  // 2 cm cube: too small (and too few pixels) -> no candidate
  render(person_with_object(1.5, 2.8, {0.0, 0.3, 1.05}, {0.02, 0.02, 0.02}), 1.4, 0.0, 1, f);
  const Cluster* c = seg.candidate(f, T, head_odom);
  if (c) {
    EXPECT_GT(c->box.extents_m[0], 0.04);  // only the forearm could pass, never the cube alone
  }
  // 0.6 m board: too large
  render(person_with_object(1.5, 2.8, {0.0, 0.2, 1.05}, {0.6, 0.45, 0.03}), 1.4, 0.0, 1, f);
  c = seg.candidate(f, T, head_odom);
  if (c) {
    EXPECT_LT(c->box.extents_m[0], 0.4);
  }
  // a 0.1 x 0.2 box: accepted
  render(person_with_object(1.5, 2.8, {0.0, 0.3, 1.05}, {0.1, 0.2, 0.06}), 1.4, 0.0, 1, f);
  c = seg.candidate(f, T, head_odom);
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->box.extents_m[0], 0.2, 0.03);
}

TEST(ShowingSegmentation, DistanceFilterDropsObjectsFartherThanTwoMetres) {
  const auto T = camera_pose(1.4);
  Segmenter seg;
  hal::TofFrame f;
  render(person_with_object(2.7, 3.5, {0.0, 0.3, 2.3}, {0.1, 0.2, 0.06}), 1.4, 0.0, 1, f);
  EXPECT_EQ(seg.candidate(f, T, std::nullopt), nullptr);
  SegmentParams p;
  p.max_distance_m = 3.0;
  Segmenter far(p);
  const Cluster* c = far.candidate(f, T, std::nullopt);
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->centroid.z(), 2.3, 0.05);
}

TEST(ShowingSegmentation, EmptyOrInvalidFrameGivesNoClusters) {
  hal::TofFrame f;
  Segmenter seg;
  EXPECT_TRUE(seg.segment(f, camera_pose(1.4)).empty());
  f.intrinsics = synthetic::tof_intrinsics();
  f.depth_m.assign(176 * 144, 0.f);
  EXPECT_TRUE(seg.segment(f, camera_pose(1.4)).empty());
}

}  // namespace
}  // namespace att::core::showing
