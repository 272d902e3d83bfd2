#include "core/people/leg_detector_augment.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/people/scan_segments.hpp"
#include "core/people/synthetic_scan.hpp"

namespace att::core::people {
namespace {

constexpr double kRefFov = 4.71238898038469;

hal::LaserScan reference_scan(const synth::World& w, double noise_m = 0.0) {
  return synth::render(w, 768, -0.5 * kRefFov, kReferenceIncrement_rad, noise_m, 3, 30.0);
}

struct Seg {
  ScanPoints pts;
  std::vector<Segment> segs;
};
Seg segments(const hal::LaserScan& s) {
  Seg r;
  scan_to_points(s, r.pts);
  segment_points(r.pts, 0.13, r.segs);
  return r;
}
/// The segment whose centroid is nearest to c.
std::size_t nearest(const Seg& s, const Eigen::Vector2d& c, double* dist = nullptr) {
  std::size_t best = 0;
  double bd = 1e9;
  for (std::size_t k = 0; k < s.segs.size(); ++k) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (auto i = s.segs[k].begin; i < s.segs[k].end; ++i) m += s.pts.xy[i];
    m /= static_cast<double>(s.segs[k].size());
    if ((m - c).norm() < bd) {
      bd = (m - c).norm();
      best = k;
    }
  }
  if (dist) *dist = bd;
  return best;
}

TEST(LegAugment, WallMovesBackByTheOffset) {
  synth::World w;
  w.lines.push_back({{3.0, -4.0}, {3.0, 4.0}});
  const auto s = reference_scan(w);
  RecedeParams p;
  p.back_m = 2.5;
  p.noise_sd_m = 0.0;
  const auto r = recede_scan(s, p);
  ASSERT_EQ(r.ranges_m.size(), s.ranges_m.size());
  const std::size_t mid = 383;  // about straight ahead
  EXPECT_NEAR(r.ranges_m[mid], 5.5 / std::cos(r.angle(mid)), 1e-3);
  // The wall spans fewer beams from farther away, and never more than its angular size.
  int before = 0, after = 0;
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
    before += s.valid(i) ? 1 : 0;
    after += r.valid(i) ? 1 : 0;
  }
  EXPECT_LT(after, before);
  EXPECT_NEAR(after, 2.0 * std::atan(4.0 / 5.5) / kReferenceIncrement_rad, 3.0);
}

TEST(LegAugment, LegKeepsItsShapeWithFewerPoints) {
  synth::World w;
  const Eigen::Vector2d c(2.0, 0.3);
  w.circles.push_back({c, 0.07});
  const auto s = reference_scan(w);
  RecedeParams p;
  p.back_m = 3.0;
  p.noise_sd_m = 0.0;
  const auto near = segments(s);
  const auto far = segments(recede_scan(s, p));
  double d = 0;
  const std::size_t kn = nearest(near, c), kf = nearest(far, c + Eigen::Vector2d(p.back_m, 0.0), &d);
  EXPECT_LT(d, 0.1);  // the arc centroid lies ~r/2 in front of the centre; the fit below is exact
  const auto& sn = near.segs[kn];
  const auto& sf = far.segs[kf];
  EXPECT_GE(sf.size(), 3u);
  EXPECT_LT(sf.size(), sn.size() / 2 + 1);  // ~5 m instead of ~2 m: 40 % of the beams
  const CircleFit fit = fit_circle(&far.pts.xy[sf.begin], sf.size());
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.radius_m, 0.07, 0.015);  // re-sampled from the near polyline: same shape
  EXPECT_NEAR((fit.centre_m - (c + Eigen::Vector2d(p.back_m, 0.0))).norm(), 0.0, 0.01);
}

TEST(LegAugment, SurfacesBesideOrBehindTheRealScannerAreDropped) {
  synth::World w;
  w.lines.push_back({{-1.0, 1.0}, {1.0, 1.0}});  // beside the scanner, partly behind
  const auto s = reference_scan(w);
  RecedeParams p;
  p.back_m = 2.0;
  p.noise_sd_m = 0.0;
  const auto r = recede_scan(s, p);
  ScanPoints pts;
  scan_to_points(r, pts);
  ASSERT_GT(pts.size(), 0u);
  for (const auto& q : pts.xy) EXPECT_GE(q.x() - p.back_m, p.min_x_m - 1e-6);  // in the real scanner's frame
}

TEST(LegAugment, NoiseGrowsWithRangeAndIsSeeded) {
  synth::World w;
  w.lines.push_back({{2.0, -3.0}, {2.0, 3.0}});
  const auto s = reference_scan(w);
  RecedeParams p;
  p.back_m = 6.0;
  const auto a = recede_scan(s, p), b = recede_scan(s, p);
  EXPECT_EQ(a.ranges_m, b.ranges_m);
  p.seed = 2;
  const auto c = recede_scan(s, p);
  EXPECT_NE(a.ranges_m, c.ranges_m);
  // Residual from the noise-free geometry: sd close to the model's at 8 m minus at 2 m.
  double ss = 0;
  int n = 0;
  for (std::size_t i = 300; i < 468; ++i) {
    if (!a.valid(i)) continue;
    const double truth = 8.0 / std::cos(a.angle(i));
    ss += std::pow(a.ranges_m[i] - truth, 2);
    ++n;
  }
  ASSERT_GT(n, 50);
  const double expect = std::sqrt(std::pow(recede_noise_sd(p, 8.0), 2) - std::pow(recede_noise_sd(p, 2.0), 2));
  EXPECT_NEAR(std::sqrt(ss / n), expect, 0.35 * expect);
}


TEST(LegAugment, MovedLegIsReSampledAtItsNewPlace) {
  synth::World w;
  const Eigen::Vector2d a(2.0, 0.1), b(2.0, -0.15);
  w.circles.push_back({a, 0.06});
  w.circles.push_back({b, 0.06});
  const auto s = reference_scan(w);
  RecedeParams p;
  p.back_m = 0.0;
  p.noise_sd_m = 0.0;
  p.min_x_m = -1e9;
  RecedeParams::Move m;
  m.centre_m = b;
  m.radius_m = 0.12;
  m.offset_m = Eigen::Vector2d(0.0, -0.25);
  p.moves.push_back(m);
  const auto moved = segments(recede_scan(s, p));
  const auto orig = segments(s);
  double d_moved = 0, d_kept = 0, d_old = 0;
  nearest(moved, b + m.offset_m + Eigen::Vector2d(-0.03, 0.0), &d_moved);
  nearest(moved, a + Eigen::Vector2d(-0.03, 0.0), &d_kept);
  nearest(moved, b + Eigen::Vector2d(-0.03, 0.0), &d_old);
  EXPECT_LT(d_moved, 0.03);  // the moved leg is where it was moved to
  EXPECT_LT(d_kept, 0.03);   // the other one stays
  EXPECT_GT(d_old, 0.1);     // nothing is left at the old place
  EXPECT_EQ(moved.segs.size(), orig.segs.size());
}

}  // namespace
}  // namespace att::core::people
