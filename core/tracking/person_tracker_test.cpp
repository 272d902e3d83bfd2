#include "core/tracking/person_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace att;
using namespace att::core;
using core::people::Detection;
using core::people::Detections;
using core::people::TrackState;
using core::tracking::PersonTracker;
using core::tracking::TrackerParams;

namespace {
constexpr double kDt = 1.0 / 40.0;

Detection leg(double x, double y, double conf = 0.9) {
  Detection d;
  d.kind = Detection::Kind::kLeg;
  d.position_m = {x, y};
  d.covariance_m2 = Eigen::Matrix2d::Identity() * 0.02 * 0.02;
  d.confidence = conf;
  return d;
}
Detection torso(double x, double y) {
  Detection d = leg(x, y);
  d.kind = Detection::Kind::kTorso;
  return d;
}
hal::Time at(int k) { return hal::time_from_seconds(k * kDt); }
Eigen::Isometry3d pose(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 0);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}
// Legs of a person at p walking along dir: alternating stride, 0.1 m either side.
Detections legs_of(const Eigen::Vector2d& p, const Eigen::Vector2d& dir, int k) {
  const Eigen::Vector2d side(-dir.y(), dir.x());
  const double phase = 0.15 * std::sin(k * 0.4);
  const Eigen::Vector2d a = p + 0.1 * side + phase * dir, b = p - 0.1 * side - phase * dir;
  return {leg(a.x(), a.y()), leg(b.x(), b.y())};
}
}  // namespace

TEST(PersonTracker, TorsoStartsTrackAndFollowsWalkingPerson) {
  PersonTracker tr;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  Eigen::Vector2d p(2, -1);
  const Eigen::Vector2d v(0, 1.0);
  for (int k = 0; k < 80; ++k) {
    p = Eigen::Vector2d(2, -1) + v * (k * kDt);
    tr.update(at(k), I, legs_of(p, v.normalized(), k), {torso(p.x(), p.y())});
  }
  const auto t = tr.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].state, TrackState::kCandidate);
  EXPECT_NEAR(t[0].position_odom_m.x(), p.x(), 0.08);
  EXPECT_NEAR(t[0].position_odom_m.y(), p.y(), 0.08);
  EXPECT_NEAR(t[0].velocity_odom_m_s.y(), 1.0, 0.2);
  EXPECT_TRUE(t[0].torso_associated);
  EXPECT_EQ(t[0].legs_associated, 2);
  EXPECT_GT(t[0].detection_rate, 0.9);
}

TEST(PersonTracker, OdometryCompensationKeepsStaticPersonStatic) {
  PersonTracker tr;
  const Eigen::Vector2d person_odom(3, 1);
  for (int k = 0; k < 120; ++k) {
    // robot drives forward and turns
    const Eigen::Isometry3d odom_T_base = pose(0.5 * k * kDt, 0.0, 0.8 * k * kDt);
    const Eigen::Vector3d pb = odom_T_base.inverse() * Eigen::Vector3d(person_odom.x(), person_odom.y(), 0);
    tr.update(at(k), odom_T_base, {leg(pb.x() + 0.1, pb.y()), leg(pb.x() - 0.1, pb.y())}, {torso(pb.x(), pb.y())});
  }
  const auto t = tr.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR((t[0].position_odom_m - person_odom).norm(), 0.0, 0.05);
  EXPECT_LT(t[0].velocity_odom_m_s.norm(), 0.15);
  // base frame: consistent with the latest pose
  const Eigen::Isometry3d last = pose(0.5 * 119 * kDt, 0.0, 0.8 * 119 * kDt);
  const Eigen::Vector3d pb = last.inverse() * Eigen::Vector3d(3, 1, 0);
  EXPECT_NEAR((t[0].position_base_m - pb.head<2>()).norm(), 0.0, 0.05);
  // covariance rotated into base: same eigenvalues, symmetric
  EXPECT_NEAR(t[0].covariance_base.trace(), t[0].covariance.trace(), 1e-9);
  EXPECT_TRUE(t[0].covariance_base.isApprox(t[0].covariance_base.transpose()));
}

TEST(PersonTracker, HungarianGivesEachTorsoToOneTrack) {
  PersonTracker tr;
  const auto I = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 40; ++k) tr.update(at(k), I, {}, {torso(2, 0), torso(2, 0.6)});
  auto t = tr.tracks();
  ASSERT_EQ(t.size(), 2u);
  for (const auto& x : t) EXPECT_TRUE(x.torso_associated);
  EXPECT_NEAR(std::abs(t[0].position_odom_m.y() - t[1].position_odom_m.y()), 0.6, 0.05);
}

TEST(PersonTracker, TwoLaserModeCreatesTracksOnlyFromTorsos) {
  TrackerParams p;
  p.auto_single_laser = false;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 40; ++k) tr.update(at(k), I, {leg(1, 1), leg(1, 1.2)}, {});
  EXPECT_EQ(tr.size(), 0u);
  tr.update(at(40), I, {leg(1, 1), leg(1, 1.2)}, {torso(1, 1.1)});
  EXPECT_EQ(tr.size(), 1u);
}

TEST(PersonTracker, SpuriousTorsoTrackIsRemoved) {
  PersonTracker tr;
  const auto I = Eigen::Isometry3d::Identity();
  tr.update(at(0), I, {}, {torso(4, 2)});
  EXPECT_EQ(tr.size(), 1u);
  for (int k = 1; k < 60; ++k) tr.update(at(k), I, {}, {});
  EXPECT_EQ(tr.size(), 0u);
}

TEST(PersonTracker, LowDetectionRateTrackIsRemoved) {
  PersonTracker tr;
  const auto I = Eigen::Isometry3d::Identity();
  // a flickering clutter object: detected in 1 of 10 scans
  for (int k = 0; k < 200; ++k) tr.update(at(k), I, {}, k % 10 == 0 ? Detections{torso(4, 2)} : Detections{});
  EXPECT_EQ(tr.size(), 0u);
}

TEST(PersonTracker, SingleLaserWalkingLegPairStartsTrack) {
  TrackerParams p;
  p.single_laser = true;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  const Eigen::Vector2d v(1.0, 0.3);
  int first = -1;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector2d c = Eigen::Vector2d(1, -1) + v * (k * kDt);
    tr.update(at(k), I, legs_of(c, v.normalized(), k), {});
    if (first < 0 && tr.size() > 0) first = k;
  }
  ASSERT_EQ(tr.size(), 1u);
  EXPECT_GE(first, p.seed_pair_hits - 1);
  EXPECT_LE(first, p.seed_window_scans);
  const auto t = tr.tracks();
  const Eigen::Vector2d c = Eigen::Vector2d(1, -1) + v * (59 * kDt);
  EXPECT_NEAR((t[0].position_odom_m - c).norm(), 0.0, 0.12);
  EXPECT_NEAR(t[0].velocity_odom_m_s.x(), v.x(), 0.35);
}

TEST(PersonTracker, SingleLaserStandingPersonGetsAndKeepsTrack) {
  TrackerParams p;
  p.single_laser = true;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.01);
  std::bernoulli_distribution seen(0.7);  // legs are missed now and then
  std::uint32_t id = 0;
  for (int k = 0; k < 40 * 30; ++k) {  // 30 s standing still, one leg often hides the other
    Detections legs;
    if (seen(rng)) legs.push_back(leg(2 + n(rng), 0.5 + n(rng)));
    if (k % 3 == 0) legs.push_back(leg(2 + n(rng), 0.72 + n(rng)));
    tr.update(at(k), I, legs, {});
    if (k == 100) {
      ASSERT_EQ(tr.size(), 1u);
      id = tr.tracks()[0].id;
    }
  }
  const auto t = tr.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].id, id);  // the same track all along
  EXPECT_NEAR(t[0].position_odom_m.x(), 2.0, 0.08);
  EXPECT_NEAR(t[0].position_odom_m.y(), 0.6, 0.12);
}

// Seeds need a mean leg confidence of seed_min_confidence (0.3, the leg detector's own
// threshold); legs the tracker accepts (min_leg_confidence lowered here) but scored below
// it never start a track, however persistent.
TEST(PersonTracker, SingleLaserLowConfidenceClutterDoesNotStartTracks) {
  TrackerParams p;
  p.single_laser = true;
  p.min_leg_confidence = 0.1;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 100; ++k) tr.update(at(k), I, {leg(1, 2, 0.28)}, {});
  EXPECT_EQ(tr.size(), 0u);
}

// A seed never seen as two legs needs seed_single_min_confidence (0.5), a pair only
// seed_min_confidence (0.3): a lone leg-like object scoring 0.4 in every scan gets no
// track, the same object at 0.55 gets one at its 6th scan (seed_single_hits), a pair of
// 0.4 legs at its 3rd. With seed_single_strict_max_hits = 8 the lone 0.4 leg gets one at
// its 8th scan.
TEST(PersonTracker, SingleLaserLoneLegNeedsHigherConfidenceThanAPair) {
  TrackerParams p;
  p.single_laser = true;
  const auto I = Eigen::Isometry3d::Identity();
  auto first_track = [&](const Detections& per_scan) {  // scan index of the first track, -1 = none
    PersonTracker tr(p);
    for (int k = 0; k < 80; ++k) {
      tr.update(at(k), I, per_scan, {});
      if (tr.size() > 0) return k;
    }
    return -1;
  };
  EXPECT_EQ(first_track({leg(1, 2, 0.4)}), -1);
  EXPECT_EQ(first_track({leg(1, 2, 0.55)}), p.seed_single_hits - 1);
  EXPECT_EQ(first_track({leg(1, 2, 0.4), leg(1, 2.25, 0.4)}), p.seed_pair_hits - 1);
  p.seed_single_strict_max_hits = 8;
  EXPECT_EQ(first_track({leg(1, 2, 0.4)}), 7);
  p.seed_single_strict_max_hits = 0;
  p.seed_single_min_confidence = 0.0;  // off: the lone 0.4 leg becomes a track at its 6th scan
  EXPECT_EQ(first_track({leg(1, 2, 0.4)}), p.seed_single_hits - 1);
}

TEST(PersonTracker, TwoPeopleCrossingKeepTheirIds) {
  PersonTracker tr;
  const auto I = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 160; ++k) {
    const double s = k * kDt;
    const Eigen::Vector2d a(1 + 1.0 * s, -0.6), b(5 - 1.0 * s, 0.6);  // pass 1.2 m apart
    Detections legs = legs_of(a, {1, 0}, k);
    const Detections lb = legs_of(b, {-1, 0}, k);
    legs.insert(legs.end(), lb.begin(), lb.end());
    tr.update(at(k), I, legs, {torso(a.x(), a.y()), torso(b.x(), b.y())});
  }
  const auto t = tr.tracks();
  ASSERT_EQ(t.size(), 2u);
  // id 1 started at a (y = -0.6) and must still be there
  for (const auto& x : t) {
    if (x.id == 1) {
      EXPECT_LT(x.position_odom_m.y(), 0.0);
    } else {
      EXPECT_GT(x.position_odom_m.y(), 0.0);
    }
  }
}

TEST(PersonTracker, VerificationAndViewsAreRecorded) {
  PersonTracker tr;
  const auto I = Eigen::Isometry3d::Identity();
  tr.update(at(0), I, {}, {torso(2, 0)});
  const auto id = tr.tracks()[0].id;
  EXPECT_TRUE(tr.on_viewed(id));
  EXPECT_TRUE(tr.on_verified(id, at(1), 1.62));
  EXPECT_TRUE(tr.on_verified(id, at(2), 0.0));  // upper body: keeps the face height
  EXPECT_FALSE(tr.on_verified(999, at(2), 1.0));
  const auto t = tr.tracks()[0];
  EXPECT_EQ(t.state, TrackState::kVerified);
  EXPECT_EQ(t.verifications, 2);
  EXPECT_EQ(t.times_viewed, 1);
  EXPECT_DOUBLE_EQ(t.face_height_m, 1.62);
  EXPECT_EQ(t.verified_at, at(1));
}

TEST(PersonTracker, StaleScansAreIgnored) {
  PersonTracker tr;
  const auto I = Eigen::Isometry3d::Identity();
  tr.update(at(10), I, {}, {torso(2, 0)});
  tr.update(at(5), I, {}, {torso(3, 0)});
  EXPECT_EQ(tr.stale_updates(), 1u);
  EXPECT_EQ(tr.size(), 1u);
}

TEST(ToBase, AppliesLaserMount) {
  Eigen::Isometry3d base_T_laser = pose(0.2, 0.0, M_PI / 2);
  base_T_laser.translation().z() = 0.24;
  Detection d = leg(1, 0);
  d.covariance_m2 << 0.04, 0, 0, 0.01;
  const auto out = core::tracking::to_base({d}, base_T_laser);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].position_m.x(), 0.2, 1e-12);
  EXPECT_NEAR(out[0].position_m.y(), 1.0, 1e-12);
  EXPECT_NEAR(out[0].covariance_m2(1, 1), 0.04, 1e-12);
  EXPECT_NEAR(out[0].covariance_m2(0, 0), 0.01, 1e-12);
}

// ---------------------------------------------------------------------------------
// Legs only with a low-recall, high-precision leg detector (issue 4).
namespace {
// A 1081-beam, 270 deg scan (laser at the base origin) of a wall at x = wall_x and of
// circular objects (legs, posts): {x, y, radius}.
hal::LaserScan scan_of(const std::vector<Eigen::Vector3d>& circles, double wall_x = 6.0) {
  hal::LaserScan s;
  s.angle_min_rad = static_cast<float>(-135.0 * M_PI / 180.0);
  s.angle_increment_rad = static_cast<float>(0.25 * M_PI / 180.0);
  s.range_min_m = 0.05f;
  s.range_max_m = 30.f;
  s.ranges_m.resize(1081);
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
    const double a = s.angle(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double r = d.x() > 0.05 ? wall_x / d.x() : 1e9;
    for (const auto& c : circles) {
      const Eigen::Vector2d o = c.head<2>();
      const double b = d.dot(o), disc = b * b - (o.squaredNorm() - c.z() * c.z());
      if (disc >= 0 && b - std::sqrt(disc) > 0) r = std::min(r, b - std::sqrt(disc));
    }
    s.ranges_m[i] = r > 29.0 ? std::numeric_limits<float>::infinity() : static_cast<float>(r);
  }
  return s;
}
}  // namespace

// A person standing still whose legs the detector finds in only ~20 % of the scans
// (each leg with p = 0.1): the old 6-of-8 / 3-of-8 seeds never fired on this.
TEST(PersonTracker, SingleLaserSparseStandingPersonGetsTrackQuicklyAndKeepsIt) {
  TrackerParams p;
  p.single_laser = true;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 0.015);
  std::bernoulli_distribution seen(0.1);
  int first = -1;
  std::uint32_t id = 0;
  int scans_with_legs = 0, lost = 0;
  const int kScans = 40 * 20;  // 20 s
  for (int k = 0; k < kScans; ++k) {
    Detections legs;
    if (seen(rng)) legs.push_back(leg(2.5 + n(rng), 0.4 + n(rng), 0.7));
    if (seen(rng)) legs.push_back(leg(2.5 + n(rng), 0.62 + n(rng), 0.7));
    scans_with_legs += !legs.empty();
    tr.update(at(k), I, legs, {});
    if (first < 0 && tr.size() > 0) {
      first = k;
      id = tr.tracks()[0].id;
    }
    if (first >= 0) {
      const auto t = tr.tracks();
      const bool ok = t.size() == 1 && t[0].id == id && (t[0].position_odom_m - Eigen::Vector2d(2.5, 0.51)).norm() < 0.2;
      lost += !ok;
    }
  }
  EXPECT_NEAR(scans_with_legs / static_cast<double>(kScans), 0.19, 0.04);
  ASSERT_GE(first, 0);
  EXPECT_LT(first, 2 * 40);  // a track within 2 s
  EXPECT_EQ(lost, 0);        // and the same one, on the person, for the whole stand
}

// A drop-out of 4 s without any leg detection: the scan still shows the legs at the
// track's place (the classifier misses them), so the track keeps its id.
TEST(PersonTracker, SingleLaserDropOutWithScanSupportKeepsId) {
  TrackerParams p;
  p.single_laser = true;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  const hal::LaserScan sc = scan_of({{2.0, 0.4, 0.06}, {2.0, 0.62, 0.06}});
  std::uint32_t id = 0;
  for (int k = 0; k < 40 * 10; ++k) {
    const bool dropout = k >= 40 * 3 && k < 40 * 7;
    Detections legs;
    if (!dropout && k % 3 == 0) legs = {leg(1.95, 0.4), leg(1.95, 0.62)};
    tr.set_leg_scan(&sc, I);
    tr.update(at(k), I, legs, {});
    if (k == 40 * 3 - 1) {
      ASSERT_EQ(tr.size(), 1u);
      id = tr.tracks()[0].id;
    }
    if (dropout) {
      ASSERT_EQ(tr.size(), 1u) << "lost at scan " << k;
      EXPECT_EQ(tr.tracks()[0].id, id);
    }
  }
  const auto t = tr.tracks();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].id, id);
  EXPECT_NEAR((t[0].position_odom_m - Eigen::Vector2d(2.0, 0.51)).norm(), 0.0, 0.15);
}

// Without the scan the same drop-out ends the candidate after max_coast_candidate_s:
// the support above is what kept it.
TEST(PersonTracker, SingleLaserDropOutWithoutScanEndsCandidate) {
  TrackerParams p;
  p.single_laser = true;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 40 * 3; ++k) tr.update(at(k), I, k % 3 == 0 ? Detections{leg(1.95, 0.4), leg(1.95, 0.62)} : Detections{}, {});
  ASSERT_EQ(tr.size(), 1u);
  for (int k = 40 * 3; k < 40 * 5; ++k) tr.update(at(k), I, {}, {});
  EXPECT_EQ(tr.size(), 0u);
}

// A verified person leaves; the laser now sees the wall through the track's place: the
// track goes within ~free_space_remove_s instead of coasting max_coast_verified_s.
TEST(PersonTracker, FreeSpaceRemovesTrackOfPersonWhoLeft) {
  TrackerParams p;
  p.single_laser = true;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  const hal::LaserScan with = scan_of({{2.0, 0.4, 0.06}, {2.0, 0.62, 0.06}}), without = scan_of({});
  for (int k = 0; k < 40 * 2; ++k) {
    tr.set_leg_scan(&with, I);
    tr.update(at(k), I, {leg(1.95, 0.4), leg(1.95, 0.62)}, {});
  }
  ASSERT_EQ(tr.size(), 1u);
  ASSERT_TRUE(tr.on_verified(tr.tracks()[0].id, at(80), 1.6));
  int gone = -1;
  for (int k = 80; k < 80 + 40 * 4 && gone < 0; ++k) {
    tr.set_leg_scan(&without, I);
    tr.update(at(k), I, {}, {});
    if (tr.size() == 0) gone = k - 80;
  }
  ASSERT_GE(gone, 0);
  EXPECT_LE(gone, static_cast<int>(std::ceil((p.free_space_remove_s + 0.1) * 40)));
}

// Scan points that are not a person do not support a track: a thin post (a table leg)
// at the place of a candidate, and a wall.
TEST(PersonTracker, ThinPostOrWallDoesNotSupportTrack) {
  for (int variant = 0; variant < 2; ++variant) {
    TrackerParams p;
    p.single_laser = true;
    PersonTracker tr(p);
    const auto I = Eigen::Isometry3d::Identity();
    // variant 0: a 4 cm post at (2, 0.5); variant 1: the track lies on a wall at x = 2.1
    const hal::LaserScan sc = variant == 0 ? scan_of({{2.0, 0.5, 0.02}}) : scan_of({}, 2.1);
    for (int k = 0; k < 40 * 2; ++k)
      tr.update(at(k), I, k % 3 == 0 ? Detections{leg(2.0, 0.4), leg(2.0, 0.62)} : Detections{}, {});
    ASSERT_EQ(tr.size(), 1u) << variant;
    for (int k = 80; k < 80 + 40 * 3; ++k) {
      tr.set_leg_scan(&sc, I);
      tr.update(at(k), I, {}, {});
    }
    EXPECT_EQ(tr.size(), 0u) << "variant " << variant;
  }
}

// A person walks, stops and stands with sparse leg detections: the coasting velocity
// decays, so the track stays on the person instead of drifting on (was: 1 m/s drift).
TEST(PersonTracker, SingleLaserCoastingTrackDoesNotDriftAway) {
  TrackerParams p;
  p.single_laser = true;
  PersonTracker tr(p);
  const auto I = Eigen::Isometry3d::Identity();
  const Eigen::Vector2d v(1.0, 0.0);
  Eigen::Vector2d c(0.5, 0.0);
  for (int k = 0; k < 80; ++k) {  // 2 s walking, detected every scan
    c = Eigen::Vector2d(0.5, 0.0) + v * (k * kDt);
    tr.update(at(k), I, legs_of(c, v, k), {});
  }
  ASSERT_EQ(tr.size(), 1u);
  // stops at c; the next detection comes 0.9 s later
  for (int k = 80; k < 80 + 36; ++k) tr.update(at(k), I, {}, {});
  ASSERT_EQ(tr.size(), 1u);
  // constant velocity would put it 0.9 m on; within CLEAR-MOT's 0.75 m with the decay
  EXPECT_LT((tr.tracks()[0].position_odom_m - c).norm(), 0.7);
}
