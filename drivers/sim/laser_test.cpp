#include "drivers/sim/laser.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/sim/people.hpp"
#include "drivers/sim/world.hpp"

namespace att::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d laser_at(double x, double y, double z, double yaw = 0, double pitch = 0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  return t;
}

Scene wall_scene(double x_face, double half_len) {
  Scene s;
  Box b;
  b.pose.translation() = Eigen::Vector3d(x_face + 0.05, 0, 1.0);
  b.half_extents_m = Eigen::Vector3d(0.05, half_len, 1.0);
  b.material.reflectivity = 0.7f;
  s.boxes.push_back(b);
  return s;
}

TEST(SimLaser, UtmDefaultsGive1081Beams) {
  LaserProfile p;
  EXPECT_EQ(laser_beam_count(p), 1081u);
  hal::LaserScan scan;
  render_laser_scan(Scene{}, laser_at(0, 0, 0.24), p, 1, scan);
  ASSERT_EQ(scan.ranges_m.size(), 1081u);
  EXPECT_NEAR(scan.angle_min_rad, -135.0 * kPi / 180, 1e-6);
  EXPECT_NEAR(scan.angle(1080), 135.0 * kPi / 180, 1e-5);
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) EXPECT_FALSE(scan.valid(i)) << i;  // empty world
}

TEST(SimLaser, WallAtKnownDistanceGivesExactRanges) {
  LaserProfile p;
  p.noise_sd_m = 0;
  hal::LaserScan scan;
  render_laser_scan(wall_scene(3.0, 5.0), laser_at(0, 0, 0.24), p, 1, scan);
  int checked = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double a = scan.angle(i);
    if (std::abs(a) < 55 * kPi / 180) {
      ASSERT_TRUE(scan.valid(i));
      EXPECT_NEAR(scan.ranges_m[i], 3.0 / std::cos(a), 1e-4) << "beam " << i;
      ++checked;
    } else if (std::abs(a) > 62 * kPi / 180) {
      EXPECT_FALSE(scan.valid(i)) << "beam " << i << " passes the wall's end";
    }
  }
  EXPECT_GT(checked, 400);
  // Intensity falls with incidence angle.
  const std::size_t centre = 540;
  EXPECT_GT(scan.intensities[centre], scan.intensities[centre + 180]);
}

TEST(SimLaser, WallSeenFromARotatedAndShiftedLaser) {
  LaserProfile p;
  p.noise_sd_m = 0;
  hal::LaserScan scan;
  // Laser at x=1 looking along +y (yaw 90 deg): the wall at x=3 is at -90 deg, 2 m away.
  render_laser_scan(wall_scene(3.0, 5.0), laser_at(1, 0, 0.5, kPi / 2), p, 1, scan);
  const std::size_t right = 180;  // -90 deg
  EXPECT_NEAR(scan.angle(right), -kPi / 2, 1e-6);
  EXPECT_NEAR(scan.ranges_m[right], 2.0, 1e-4);
}

// Spread of the range error on a flat wall seen from `dist` (beams within 55 deg).
double wall_noise_sd(const LaserProfile& p, double dist, double* mean_out = nullptr) {
  hal::LaserScan scan;
  render_laser_scan(wall_scene(dist, 50.0), laser_at(0, 0, 0.24), p, 42, scan);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double a = scan.angle(i);
    if (std::abs(a) > 55 * kPi / 180) continue;
    const double r = dist / std::cos(a);
    const double e = (scan.ranges_m[i] - r) / range_noise_sd(p, r);  // normalised error
    sum += e;
    sum2 += e * e;
    ++n;
  }
  const double mean = sum / n;
  if (mean_out) *mean_out = mean;
  return std::sqrt(sum2 / n - mean * mean);
}

TEST(SimLaser, NoiseHasTheConfiguredSpread) {
  LaserProfile p;  // 1 cm (datasheet), reached at 10 m
  double mean = 0;
  EXPECT_NEAR(wall_noise_sd(p, 3.0, &mean), 1.0, 0.1);  // normalised: N(0, 1)
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(range_noise_sd(p, 10.0), 0.01, 1e-12);
  EXPECT_NEAR(range_noise_sd(p, 20.0), 0.01, 1e-12);
  EXPECT_NEAR(range_noise_sd(p, 2.0), 0.0032, 1e-12);
  // A real UTM-30LX is quieter close up: at 2 m the error is well under the datasheet's 1 cm.
  hal::LaserScan scan;
  render_laser_scan(wall_scene(2.0, 5.0), laser_at(0, 0, 0.24), p, 42, scan);
  double s2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double a = scan.angle(i);
    if (std::abs(a) > 20 * kPi / 180) continue;
    s2 += std::pow(scan.ranges_m[i] - 2.0 / std::cos(a), 2);
    ++n;
  }
  EXPECT_LT(std::sqrt(s2 / n), 0.0045);
  EXPECT_GT(std::sqrt(s2 / n), 0.0025);
}

TEST(SimLaser, MixedReturnsBetweenANearEdgeAndTheBackground) {
  // A pole 1.5 m in front of a wall 3 m away: beams just past the pole's silhouette return
  // ranges between the two surfaces in about half of the edges; a flat wall has none.
  LaserProfile p;
  p.noise_sd_m = 0.002;
  Scene s = wall_scene(3.0, 5.0);
  Cylinder pole;
  pole.a_m = Eigen::Vector3d(1.5, 0, 0);
  pole.b_m = Eigen::Vector3d(1.5, 0, 1);
  pole.radius_m = 0.05;
  s.cylinders.push_back(pole);
  int mixed = 0, edges = 0, wall_mixed = 0;
  hal::LaserScan scan;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    render_laser_scan(s, laser_at(0, 0, 0.24), p, seed, scan);
    for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
      const double a = scan.angle(i);
      const double r = scan.ranges_m[i];
      if (std::abs(a) < 0.2) {
        if (r > 1.5 && r < 2.95) ++mixed;
      } else if (std::abs(a) < 55 * kPi / 180 && std::abs(r - 3.0 / std::cos(a)) > 0.02) {
        ++wall_mixed;
      }
    }
    edges += 2;
  }
  EXPECT_GT(mixed, edges / 4);
  EXPECT_LT(mixed, 3 * edges / 4);
  EXPECT_EQ(wall_mixed, 0);
  // The ideal laser (noise 0) has no mixed returns.
  p.noise_sd_m = 0;
  render_laser_scan(s, laser_at(0, 0, 0.24), p, 1, scan);
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i)
    if (std::abs(scan.angle(i)) < 0.2) {
      EXPECT_FALSE(scan.ranges_m[i] > 1.5f && scan.ranges_m[i] < 2.95f) << i;
    }
}

TEST(SimLaser, CylinderGivesTheRightArc) {
  LaserProfile p;
  p.noise_sd_m = 0;
  const double D = 2.0, r = 0.06;  // a leg at 2 m
  Scene s;
  Cylinder c;
  c.a_m = Eigen::Vector3d(D, 0, 0);
  c.b_m = Eigen::Vector3d(D, 0, 0.5);
  c.radius_m = r;
  s.cylinders.push_back(c);
  hal::LaserScan scan;
  render_laser_scan(s, laser_at(0, 0, 0.24), p, 1, scan);
  const double half = std::asin(r / D);
  int hits = 0;
  double amin = 1e9, amax = -1e9;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double a = scan.angle(i);
    if (!scan.valid(i)) {
      EXPECT_GT(std::abs(a), half - 1e-6) << "beam " << i << " should hit";
      continue;
    }
    ++hits;
    amin = std::min(amin, a);
    amax = std::max(amax, a);
    const double expect = D * std::cos(a) - std::sqrt(r * r - D * D * std::sin(a) * std::sin(a));
    EXPECT_NEAR(scan.ranges_m[i], expect, 1e-4) << "beam " << i;
  }
  const double inc = p.resolution_deg * kPi / 180;
  // The outermost hits lie within one beam step inside the true silhouette.
  EXPECT_LE(amax - amin, 2 * half + 1e-9);
  EXPECT_GE(amax - amin, 2 * half - 2 * inc);
  EXPECT_NEAR(hits, 2 * half / inc, 1.0);
  EXPECT_NEAR(scan.ranges_m[540], D - r, 1e-4);
}

TEST(SimLaser, CapsuleAndFlatCylinderDifferOnlyAtTheEnds) {
  LaserProfile p;
  p.noise_sd_m = 0;
  Scene s;
  Cylinder c;  // horizontal capsule crossing the scan plane end-on: its sphere end at x=2
  c.a_m = Eigen::Vector3d(2.0, 0, 0.24);
  c.b_m = Eigen::Vector3d(3.0, 0, 0.24);
  c.radius_m = 0.05;
  c.capped_spheres = true;
  s.cylinders.push_back(c);
  hal::LaserScan scan;
  render_laser_scan(s, laser_at(0, 0, 0.24), p, 1, scan);
  EXPECT_NEAR(scan.ranges_m[540], 1.95, 1e-4);
  s.cylinders[0].capped_spheres = false;
  render_laser_scan(s, laser_at(0, 0, 0.24), p, 1, scan);
  EXPECT_NEAR(scan.ranges_m[540], 2.0, 1e-4);
}

TEST(SimLaser, EllipsoidCrossSectionShrinksAwayFromItsCentre) {
  LaserProfile p;
  p.noise_sd_m = 0;
  Scene s;
  Ellipsoid e;
  e.pose.translation() = Eigen::Vector3d(2.0, 0, 1.0);
  e.radii_m = Eigen::Vector3d(0.2, 0.3, 0.4);
  s.ellipsoids.push_back(e);
  hal::LaserScan scan;
  render_laser_scan(s, laser_at(0, 0, 1.0), p, 1, scan);
  EXPECT_NEAR(scan.ranges_m[540], 1.8, 1e-4);
  render_laser_scan(s, laser_at(0, 0, 1.2), p, 1, scan);  // half way up: scale sqrt(0.75)
  EXPECT_NEAR(scan.ranges_m[540], 2.0 - 0.2 * std::sqrt(0.75), 1e-4);
  render_laser_scan(s, laser_at(0, 0, 1.45), p, 1, scan);  // above it
  EXPECT_FALSE(scan.valid(540));
}

TEST(SimLaser, NoReturnPastMaxRange) {
  LaserProfile p;
  p.noise_sd_m = 0;
  hal::LaserScan scan;
  render_laser_scan(wall_scene(31.0, 5.0), laser_at(0, 0, 0.24), p, 1, scan);
  EXPECT_TRUE(std::isinf(scan.ranges_m[540]));
  p.range_max_m = 40;
  render_laser_scan(wall_scene(31.0, 5.0), laser_at(0, 0, 0.24), p, 1, scan);
  EXPECT_NEAR(scan.ranges_m[540], 31.0, 1e-4);
}

TEST(SimLaser, TiltedLaserSeesTheFloor) {
  LaserProfile p;
  p.noise_sd_m = 0;
  hal::LaserScan scan;
  const double pitch = 10 * kPi / 180;  // nose down
  render_laser_scan(Scene{}, laser_at(0, 0, 0.24, 0, pitch), p, 1, scan);
  EXPECT_NEAR(scan.ranges_m[540], 0.24 / std::sin(pitch), 1e-4);
}

TEST(SimLaser, ProfileParametersAreHonoured) {
  LaserProfile p;
  p.fov_deg = 180;
  p.resolution_deg = 0.5;
  p.noise_sd_m = 0;
  hal::LaserScan scan;
  render_laser_scan(wall_scene(3.0, 5.0), laser_at(0, 0, 0.24), p, 1, scan);
  ASSERT_EQ(scan.ranges_m.size(), 361u);
  EXPECT_NEAR(scan.ranges_m[180], 3.0, 1e-4);
}

TEST(SimLaser, SameSeedSameBytesOtherSeedOtherNoise) {
  LaserProfile p;
  hal::LaserScan a, b, c;
  render_laser_scan(wall_scene(3.0, 5.0), laser_at(0, 0, 0.24), p, 7, a);
  render_laser_scan(wall_scene(3.0, 5.0), laser_at(0, 0, 0.24), p, 7, b);
  render_laser_scan(wall_scene(3.0, 5.0), laser_at(0, 0, 0.24), p, 8, c);
  EXPECT_EQ(0, std::memcmp(a.ranges_m.data(), b.ranges_m.data(), a.ranges_m.size() * sizeof(float)));
  EXPECT_NE(0, std::memcmp(a.ranges_m.data(), c.ranges_m.data(), a.ranges_m.size() * sizeof(float)));
}


// ---- trouser legs (TrouserLeg) ----

TrouserLeg vertical_trouser(double x, double y, double across, double deep) {
  TrouserLeg t;
  t.knee_m = Eigen::Vector3d(x, y, 0.5);
  t.hem_m = Eigen::Vector3d(x, y, 0.03);
  t.lateral = Eigen::Vector3d::UnitY();  // body facing -x or +x: across = y
  t.across_m = across;
  t.deep_m = deep;
  return t;
}

/// Points of the scan (laser frame) within `radius` of (x, y).
std::vector<Eigen::Vector2d> points_near(const hal::LaserScan& scan, double x, double y, double radius) {
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (!std::isfinite(scan.ranges_m[i])) continue;
    const double a = scan.angle(i);
    const Eigen::Vector2d q(scan.ranges_m[i] * std::cos(a), scan.ranges_m[i] * std::sin(a));
    if ((q - Eigen::Vector2d(x, y)).norm() < radius) out.push_back(q);
  }
  return out;
}

TEST(SimLaserTrousers, CircularTrouserWithoutFoldsIsTheCylindersArc) {
  // across = deep, no harmonics, no flare: the 64-gon is within r (1 - cos(pi/64)) =
  // 0.09 mm of the circle, so the ranges match the capsule's to 0.2 mm where the beam
  // meets the surface head-on, and to 2 mm at grazing incidence.
  LaserProfile p;
  p.noise_sd_m = 0;
  const TrouserLeg t = vertical_trouser(2.0, 0.1, 0.075, 0.075);
  Scene cyl;
  Cylinder c;
  c.a_m = t.knee_m;
  c.b_m = t.hem_m;
  c.radius_m = 0.075;
  cyl.cylinders.push_back(c);
  hal::LaserScan a, b;
  render_laser_scan(Scene{}, {t}, laser_at(0, 0, 0.24), p, 1, a);
  render_laser_scan(cyl, laser_at(0, 0, 0.24), p, 1, b);
  int hits = 0;
  for (std::size_t i = 0; i < a.ranges_m.size(); ++i) {
    ASSERT_EQ(std::isfinite(a.ranges_m[i]), std::isfinite(b.ranges_m[i])) << i;
    if (!std::isfinite(a.ranges_m[i])) continue;
    const double off = std::abs(std::sin(a.angle(i) - std::atan2(0.1, 2.0))) * std::hypot(2.0, 0.1);
    EXPECT_NEAR(a.ranges_m[i], b.ranges_m[i], off < 0.06 ? 2e-4 : 2e-3) << i;
    ++hits;
  }
  EXPECT_GE(hits, 15);  // 0.15 m at 2 m, 0.25 deg: ~17 beams
}

TEST(SimLaserTrousers, EllipseIsWiderAcrossThanDeep) {
  // Seen along its deep axis (from the front) the cut is 2 x across wide; turned by 90 deg
  // (from the side) 2 x deep.
  LaserProfile p;
  p.noise_sd_m = 0;
  hal::LaserScan scan;
  TrouserLeg t = vertical_trouser(2.0, 0.0, 0.09, 0.06);
  render_laser_scan(Scene{}, {t}, laser_at(0, 0, 0.24), p, 1, scan);
  auto front = points_near(scan, 2.0, 0.0, 0.15);
  ASSERT_GT(front.size(), 10u);
  EXPECT_NEAR((front.back() - front.front()).norm(), 0.18, 0.02);  // minus up to a beam spacing per side
  EXPECT_NEAR(front[front.size() / 2].x(), 2.0 - 0.06, 0.003);  // nearest point: the deep semi-axis
  t.lateral = Eigen::Vector3d::UnitX();
  render_laser_scan(Scene{}, {t}, laser_at(0, 0, 0.24), p, 1, scan);
  auto side = points_near(scan, 2.0, 0.0, 0.15);
  ASSERT_GT(side.size(), 6u);
  EXPECT_NEAR((side.back() - side.front()).norm(), 0.12, 0.02);
  EXPECT_NEAR(side[side.size() / 2].x(), 2.0 - 0.09, 0.003);
}

TEST(SimLaserTrousers, FoldsMakeTheCutIrregularAndFlareWidensTowardsTheHem) {
  TrouserLeg t = vertical_trouser(0, 0, 0.08, 0.08);
  std::vector<Eigen::Vector2d> cut;
  ASSERT_TRUE(trouser_cut(t, 0.24, 64, cut));
  for (const auto& v : cut) EXPECT_NEAR(v.norm(), 0.08, 1e-12);
  t.amp[1] = 0.05f;  // 3rd harmonic, 5 % of the radius
  ASSERT_TRUE(trouser_cut(t, 0.24, 64, cut));
  double lo = 1, hi = 0;
  for (const auto& v : cut) {
    lo = std::min(lo, v.norm());
    hi = std::max(hi, v.norm());
  }
  EXPECT_NEAR(lo, 0.08 * 0.95, 1e-4);
  EXPECT_NEAR(hi, 0.08 * 1.05, 1e-4);
  // Flare 0.3: at the knee 70 % of the hem size, linear in between.
  t.amp.fill(0.f);
  t.flare = 0.3;
  ASSERT_TRUE(trouser_cut(t, 0.5, 64, cut));
  EXPECT_NEAR(cut[0].norm(), 0.08 * 0.7, 1e-9);
  ASSERT_TRUE(trouser_cut(t, 0.03, 64, cut));
  EXPECT_NEAR(cut[0].norm(), 0.08, 1e-9);
  // Outside the tube's height range: no cut.
  EXPECT_FALSE(trouser_cut(t, 0.6, 64, cut));
  EXPECT_FALSE(trouser_cut(t, 0.01, 64, cut));
}

TEST(SimLaserTrousers, TiltedShankIsStretchedAlongTheSwing) {
  // A shank tilted by 30 deg forwards (+x) is cut by the level plane in an ellipse
  // 1 / cos(30 deg) longer along x.
  TrouserLeg t;
  t.knee_m = Eigen::Vector3d(0, 0, 0.5);
  t.hem_m = Eigen::Vector3d(0.47 * std::tan(kPi / 6), 0, 0.03);
  t.lateral = Eigen::Vector3d::UnitY();
  t.across_m = t.deep_m = 0.07;
  std::vector<Eigen::Vector2d> cut;
  ASSERT_TRUE(trouser_cut(t, 0.24, 64, cut));
  double xmin = 1, xmax = -1, ymin = 1, ymax = -1;
  for (const auto& v : cut) {
    xmin = std::min(xmin, v.x());
    xmax = std::max(xmax, v.x());
    ymin = std::min(ymin, v.y());
    ymax = std::max(ymax, v.y());
  }
  EXPECT_NEAR(ymax - ymin, 0.14, 1e-3);
  EXPECT_NEAR(xmax - xmin, 0.14 / std::cos(kPi / 6), 1e-3);
}

TEST(SimLaserTrousers, SameSeedSameBytesAndTiltedLaserSeesACapsule) {
  LaserProfile p;
  TrouserLeg t = vertical_trouser(1.5, -0.2, 0.085, 0.065);
  for (int k = 0; k < kTrouserHarmonics; ++k) {
    t.amp[static_cast<std::size_t>(k)] = 0.02f / static_cast<float>(k + 2);
    t.phase[static_cast<std::size_t>(k)] = 0.7f * static_cast<float>(k);
  }
  hal::LaserScan a, b;
  render_laser_scan(wall_scene(3.0, 5.0), {t}, laser_at(0, 0, 0.24), p, 9, a);
  render_laser_scan(wall_scene(3.0, 5.0), {t}, laser_at(0, 0, 0.24), p, 9, b);
  ASSERT_EQ(a.ranges_m.size(), b.ranges_m.size());
  EXPECT_EQ(0, std::memcmp(a.ranges_m.data(), b.ranges_m.data(), a.ranges_m.size() * sizeof(float)));
  EXPECT_GT(points_near(a, 1.5, -0.2, 0.12).size(), 10u);
  // A laser pitched down by 2 deg still sees the leg (as the mean capsule).
  render_laser_scan(Scene{}, {t}, laser_at(0, 0, 0.24, 0, 2 * kPi / 180), p, 9, a);
  EXPECT_GT(points_near(a, 1.5, -0.2, 0.15).size(), 5u);
}


// People standing at ease have their feet apart (leg_tracker's annotated real scans: the
// legs of people standing still are 0.20-0.35 m apart, median 0.29 m; docs/eval/legs.md),
// so the robot's 0.24 m laser sees a standing person's two trouser legs as two segments,
// not as one merged blob; walking legs still swing below the hips.
Scenario stance_scenario() {
  const auto dir = std::filesystem::temp_directory_path() / "att_sim_laser_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / "stance.yaml";
  std::ofstream(p) << R"(name: stance
seed: 3
duration_s: 12
people:
  - {name: alice, height_m: 1.62, start_m: [2.0, 0.0], start_yaw_rad: 3.14159265,
     script: [{stand: {duration_s: 4}}, {walk: {to_m: [[2.0, 3.0]], speed_m_s: 1.0}}, {stand: {duration_s: 4}}]}
  - {name: bob, height_m: 1.90, start_m: [2.5, -1.0], start_yaw_rad: 2.8, script: [{stand: {duration_s: 12}}]}
)";
  return load_scenario(p.string());
}

double cut_distance(const BodyPose& b, double h) {
  auto cut = [&](int k) {
    const Eigen::Vector3d a = b.knee[static_cast<std::size_t>(k)], c = b.ankle[static_cast<std::size_t>(k)];
    const double u = (h - a.z()) / (c.z() - a.z());
    return Eigen::Vector3d(a + u * (c - a));
  };
  return (cut(0) - cut(1)).head<2>().norm();
}

TEST(SimLaserPeople, StandingLegsAreApartAsInTheRealScans) {
  const Scenario sc = stance_scenario();
  const RobotTrajectory robot(sc.robot_start, sc.robot_motion);
  for (int i = 0; i < 2; ++i) {
    const PersonModel pm(sc, i, robot);
    const double d = cut_distance(pm.pose(1.0), 0.24);
    const double k = pm.spec().height_m / 1.75;
    EXPECT_GE(d, 0.22 * k - 0.01) << pm.spec().name;
    EXPECT_LE(d, 0.32 * k + 0.01) << pm.spec().name;
    EXPECT_GT(d, 2 * pm.dims().hip_half_width + 0.01) << pm.spec().name;  // wider than the hips
    EXPECT_DOUBLE_EQ(d, cut_distance(PersonModel(sc, i, robot).pose(1.0), 0.24));  // deterministic
  }
  // Walking (mid-walk, gait ramp complete): the legs' lateral offset is the hips' again.
  const PersonModel alice(sc, 0, robot);
  const BodyPose w = alice.pose(5.5);
  const Eigen::Vector3d left(-std::sin(w.yaw), std::cos(w.yaw), 0);
  EXPECT_NEAR((w.ankle[0] - w.ankle[1]).dot(left), 2 * alice.dims().hip_half_width, 1e-9);
}

TEST(SimLaserPeople, StandingPeoplesTrouserLegsDoNotTouch) {
  // Eight people of different heights standing 2.2 m from the robot, facing it.
  const auto dir = std::filesystem::temp_directory_path() / "att_sim_laser_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "standing.yaml";
  std::ofstream(file) << "name: standing\nseed: 4\nduration_s: 4\npeople:\n"
                       "  - {name: ann, height_m: 1.55, start_m: [0.752, -2.067], start_yaw_rad: 1.9199, script: [{stand: {duration_s: 4}}]}\n"
                       "  - {name: ben, height_m: 1.70, start_m: [1.414, -1.685], start_yaw_rad: 2.2689, script: [{stand: {duration_s: 4}}]}\n"
                       "  - {name: cleo, height_m: 1.62, start_m: [1.905, -1.100], start_yaw_rad: 2.6180, script: [{stand: {duration_s: 4}}]}\n"
                       "  - {name: dev, height_m: 1.88, start_m: [2.167, -0.382], start_yaw_rad: 2.9671, script: [{stand: {duration_s: 4}}]}\n"
                       "  - {name: eva, height_m: 1.75, start_m: [2.167, 0.382], start_yaw_rad: 3.3161, script: [{stand: {duration_s: 4}}]}\n"
                       "  - {name: finn, height_m: 1.95, start_m: [1.905, 1.100], start_yaw_rad: 3.6652, script: [{stand: {duration_s: 4}}]}\n"
                       "  - {name: gus, height_m: 1.66, start_m: [1.414, 1.685], start_yaw_rad: 4.0143, script: [{stand: {duration_s: 4}}]}\n"
                       "  - {name: hana, height_m: 1.80, start_m: [0.752, 2.067], start_yaw_rad: 4.3633, script: [{stand: {duration_s: 4}}]}";
  const Scenario sc = load_scenario(file.string());
  const World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  const RobotTrajectory robot(sc.robot_start, sc.robot_motion);
  const Eigen::Isometry3d laser_T_world = (w.base_pose(w.stamp_at(1.0)) * hal::RobotGeometry{}.laser_low.transform()).inverse();
  hal::LaserScan scan;
  w.render_laser(w.stamp_at(1.0), 0, 40, scan);
  std::vector<double> gaps;
  for (int i = 0; i < static_cast<int>(sc.people.size()); ++i) {
    const BodyPose b = PersonModel(sc, i, robot).pose(1.0);
    const Eigen::Vector2d at = (laser_T_world * b.root).head<2>();
    const Eigen::Vector2d left = (laser_T_world.linear() * Eigen::Vector3d(-std::sin(b.yaw), std::cos(b.yaw), 0)).head<2>();
    // The points on the person's left and right leg (within 0.3 m of the root), and the
    // smallest distance between the two sets: ~0 where the trouser legs touch.
    std::vector<Eigen::Vector2d> l, r;
    for (std::size_t k = 0; k < scan.ranges_m.size(); ++k) {
      if (!scan.valid(k)) continue;
      const double a = scan.angle(k);
      const Eigen::Vector2d q(scan.ranges_m[k] * std::cos(a), scan.ranges_m[k] * std::sin(a));
      if ((q - at).norm() > 0.3) continue;
      ((q - at).dot(left) > 0 ? l : r).push_back(q);
    }
    ASSERT_GE(l.size(), 3u);
    ASSERT_GE(r.size(), 3u);
    double gap = 1e9;
    for (const auto& p : l)
      for (const auto& q : r) gap = std::min(gap, (p - q).norm());
    gaps.push_back(gap);
  }
  std::sort(gaps.begin(), gaps.end());
  // Apart as in the real scans: the hems of a standing person's trouser legs do not touch
  // (at hip width, 0.16-0.20 m between the shanks, they do: gaps of one beam spacing).
  EXPECT_GT(gaps.front(), 0.03);
  EXPECT_GT(gaps[gaps.size() / 2], 0.05);
}

}  // namespace
}  // namespace att::sim
