#include "core/people/scan_segments.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/people/synthetic_scan.hpp"

namespace att::core::people {
namespace {

TEST(ScanSegments, DropsInvalidBeams) {
  hal::LaserScan s;
  s.angle_min_rad = 0.f;
  s.angle_increment_rad = 0.01f;
  s.range_min_m = 0.1f;
  s.range_max_m = 10.f;
  s.ranges_m = {1.f, NAN, 0.05f, 11.f, INFINITY, 2.f};
  ScanPoints p;
  scan_to_points(s, p);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.beam[0], 0u);
  EXPECT_EQ(p.beam[1], 5u);
  EXPECT_NEAR(p.xy[1].norm(), 2.0, 1e-6);
  scan_to_points(s, p, 1.5);
  EXPECT_EQ(p.size(), 1u);
}

TEST(ScanSegments, SplitsAtRangeJumps) {
  // A wall at 3 m with two circles (legs) in front of it: wall | leg | wall | leg | wall.
  synth::World w;
  w.lines.push_back({{3, -5}, {3, 5}});
  w.circles.push_back({{1.5, 0.3}, 0.06});
  w.circles.push_back({{1.5, -0.3}, 0.06});
  const auto scan = synth::render(w, 361, -0.5, 1.0 / 360.0);
  ScanPoints p;
  std::vector<Segment> segs;
  scan_to_points(scan, p);
  segment_points(p, 0.13, segs);
  ASSERT_EQ(segs.size(), 5u);
  std::uint32_t total = 0;
  for (const auto& s : segs) total += s.size();
  EXPECT_EQ(total, p.size());
  // The second and fourth segments are the legs: centroids near the circles' fronts.
  const auto leg = describe_segment(p, segs, 1);
  EXPECT_NEAR(leg.centroid_m.y(), -0.3, 0.03);
  EXPECT_LT(leg.width_m, 0.13);
  // A huge threshold keeps everything in one segment.
  segment_points(p, 10.0, segs);
  EXPECT_EQ(segs.size(), 1u);
}

TEST(ScanSegments, CircleFeaturesRecoverRadius) {
  synth::World w;
  w.circles.push_back({{2.0, 0.0}, 0.08});
  const auto scan = synth::render(w, 1081, -2.35, 4.7 / 1080.0);
  ScanPoints p;
  std::vector<Segment> segs;
  scan_to_points(scan, p);
  segment_points(p, 0.13, segs);
  ASSERT_EQ(segs.size(), 1u);
  const auto d = describe_segment(p, segs, 0);
  EXPECT_GE(d.features[kFeatPointCount], 10.f);
  EXPECT_NEAR(d.features[kFeatRadius], 0.08, 0.005);
  EXPECT_LT(d.features[kFeatCircularity], 0.002);
  EXPECT_GT(d.features[kFeatLinearity], 0.01);
  EXPECT_NEAR(d.features[kFeatMeanCurvature], 1.0 / 0.08, 2.0);
  EXPECT_NEAR(d.features[kFeatRange], 1.95, 0.05);
  EXPECT_FLOAT_EQ(d.features[kFeatJumpPrev], static_cast<float>(kJumpCap_m));
}

// Feature version 2: a wall behind a leg (0.6 m or 2 m behind it, also seen between a
// person's two legs) is background and does not change the leg's features: the leg
// looks as it does in an open hall (jumps at kJumpCap_m). The other leg beside it still
// gives a short jump.
TEST(ScanSegments, LegFeaturesIgnoreTheWallBehind) {
  static_assert(kLegFeatureCount == 14 && kLegFeatureVersion == 2);
  auto leg_features = [](const synth::World& w, std::size_t& n_segments) {
    const auto scan = synth::render(w, 1081, -2.35, 4.7 / 1080.0);
    ScanPoints p;
    std::vector<Segment> segs;
    scan_to_points(scan, p);
    segment_points(p, 0.13, segs);
    n_segments = segs.size();
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const auto d = describe_segment(p, segs, i);
      if ((d.centroid_m - Eigen::Vector2d(1.93, 0.0)).norm() < 0.05) return d.features;
    }
    ADD_FAILURE() << "leg segment not found";
    return LegFeatures{};
  };
  synth::World open;
  open.circles.push_back({{2.0, 0.0}, 0.08});
  std::size_t n = 0;
  const LegFeatures ref = leg_features(open, n);
  EXPECT_EQ(n, 1u);
  EXPECT_FLOAT_EQ(ref[kFeatJumpPrev], static_cast<float>(kJumpCap_m));
  EXPECT_FLOAT_EQ(ref[kFeatJumpNext], static_cast<float>(kJumpCap_m));
  for (double wall_x : {2.68, 4.0}) {  // 0.6 m and 2 m behind the leg's back
    synth::World room = open;
    room.lines.push_back({{wall_x, -3.0}, {wall_x, 3.0}});
    const LegFeatures f = leg_features(room, n);
    EXPECT_EQ(n, 3u);  // wall | leg | wall
    for (int k = 0; k < kLegFeatureCount; ++k) EXPECT_EQ(f[static_cast<std::size_t>(k)], ref[static_cast<std::size_t>(k)]) << k;

    // The other leg 0.35 m to the left (the scan's next side), with the wall between.
    room.circles.push_back({{2.05, 0.35}, 0.07});
    const LegFeatures g = leg_features(room, n);
    EXPECT_EQ(n, 5u);  // wall | leg | wall slice | other leg | wall
    EXPECT_FLOAT_EQ(g[kFeatJumpPrev], static_cast<float>(kJumpCap_m));
    EXPECT_GT(g[kFeatJumpNext], 0.13f);
    EXPECT_LT(g[kFeatJumpNext], 0.3f);
    for (int k = 0; k < kLegFeatureCount; ++k) {
      if (k == kFeatJumpNext) continue;
      EXPECT_EQ(g[static_cast<std::size_t>(k)], ref[static_cast<std::size_t>(k)]) << k;
    }
  }
  // Something at the leg's depth is not background: a box 0.3 m to the right.
  synth::World box = open;
  box.lines.push_back({{1.95, -0.6}, {1.95, -0.3}});
  const LegFeatures h = leg_features(box, n);
  EXPECT_EQ(n, 2u);
  EXPECT_LT(h[kFeatJumpPrev], 0.3f);
}

TEST(ScanSegments, LineFeaturesOfWall) {
  synth::World w;
  w.lines.push_back({{2, -0.5}, {2, 0.5}});
  const auto scan = synth::render(w, 1081, -2.35, 4.7 / 1080.0);
  ScanPoints p;
  std::vector<Segment> segs;
  scan_to_points(scan, p);
  segment_points(p, 0.13, segs);
  ASSERT_EQ(segs.size(), 1u);
  const auto d = describe_segment(p, segs, 0);
  EXPECT_LT(d.features[kFeatLinearity], 1e-4);
  EXPECT_NEAR(d.width_m, 1.0, 0.02);
  EXPECT_LT(d.features[kFeatMeanAngularDiff], 1e-3);
}

TEST(ScanSegments, CircleFitDegenerate) {
  const Eigen::Vector2d pts[3] = {{0, 0}, {1, 0}, {2, 0}};
  EXPECT_FALSE(fit_circle(pts, 3).ok);
  EXPECT_FALSE(fit_circle(pts, 2).ok);
  const Eigen::Vector2d q[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  const auto f = fit_circle(q, 4);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.radius_m, 1.0, 1e-9);
  EXPECT_NEAR(f.centre_m.norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace att::core::people
