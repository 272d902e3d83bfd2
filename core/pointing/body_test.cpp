#include "core/pointing/body.hpp"

#include <gtest/gtest.h>

#include "core/pointing/head.hpp"
#include "core/pointing/pointing_pipeline.hpp"
#include "core/pointing/testing/synthetic.hpp"

namespace att::core::pointing {
namespace {

using testing::SynthPerson;
using testing::SynthScene;

const hal::Intrinsics kSr4000 = testing::intrinsics(176, 144, 43.6, 34.6);


Eigen::Vector3f up_optical(const SynthScene& s) {
  return (testing::camera_pose(s).linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
}
Eigen::Vector3f to_optical(const SynthScene& s, const Eigen::Vector3d& w) {
  return (testing::camera_pose(s).inverse() * w).cast<float>();
}

TEST(JumpEdge, RemovesMixedPixelsBetweenBoxAndWall) {
  SynthScene s;
  s.wall_x_m = 3.0;
  s.boxes.push_back({{1.5, -0.27, 1.13}, {1.8, 0.33, 1.71}});
  hal::TofFrame f;
  testing::render(s, kSr4000, f);
  Cloud c;
  make_cloud(f, c);
  std::vector<std::uint8_t> edge;
  const int n = jump_edge_filter(c, PixelRect{0, 0, c.width, c.height}, 10.0 * M_PI / 180, edge);
  int mixed = 0, mixed_removed = 0, flat = 0, flat_removed = 0;
  for (int v = 1; v + 1 < c.height; ++v)
    for (int u = 1; u + 1 < c.width; ++u) {
      if (!c.ok(u, v)) continue;
      const float z = c.at(u, v).z();
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      if (z > 1.6f && z < 2.9f) {  // between the box front (1.5) and the wall (3.0): mixed
        ++mixed;
        mixed_removed += edge[i];
      }
      // Interior of the wall, far from the box silhouette.
      if (z > 2.99f && (u < 30 || u > 146)) {
        ++flat;
        flat_removed += edge[i];
      }
    }
  ASSERT_GT(mixed, 20);
  EXPECT_EQ(mixed_removed, mixed);
  EXPECT_GT(flat, 1000);
  EXPECT_EQ(flat_removed, 0);
  EXPECT_GE(n, mixed);
}

TEST(JumpEdge, KeepsSlantedPlane) {
  SynthScene s;
  s.wall_x_m = -1;
  s.has_plane = true;
  // A plane at 45 deg to the optical axis, crossing the axis 2 m ahead.
  s.plane_n = Eigen::Vector3d(std::cos(45 * M_PI / 180), std::sin(45 * M_PI / 180), 0).normalized();
  s.plane_d = s.plane_n.dot(Eigen::Vector3d(2, 0, 1.4));
  hal::TofFrame f;
  testing::render(s, kSr4000, f, 0.003);
  Cloud c;
  make_cloud(f, c);
  std::vector<std::uint8_t> edge;
  int valid = 0;
  for (auto x : c.valid) valid += x;
  ASSERT_GT(valid, 20000);
  const int n = jump_edge_filter(c, PixelRect{0, 0, c.width, c.height}, 10.0 * M_PI / 180, edge);
  EXPECT_EQ(n, 0);
}

struct BodyFixture : ::testing::Test {
  SynthScene s;
  SynthPerson p;
  hal::TofFrame f;
  Cloud c;
  BodyResult r;
  void build(const Eigen::Vector3d& arm_dir, double noise = 0.0) {
    p.arm_dir = arm_dir;
    testing::add_person(s, p);
    testing::render(s, kSr4000, f, noise);
    make_cloud(f, c);
    BodySegmenter seg;
    seg.segment(c, f.intrinsics, to_optical(s, p.eye + Eigen::Vector3d(0.0, 0, 0)), up_optical(s), r);
  }
};

TEST_F(BodyFixture, RegionGrowingRespectsBoundsAndDoesNotLeakIntoWall) {
  // Person at 2.8 m (so the camera sees below the 1 m bound), wall 50 cm behind.
  p.pos = Eigen::Vector3d(2.8, 0, 0);
  s.wall_x_m = 3.3;
  build(Eigen::Vector3d(-0.5, 0.8, 0.1));
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.body_points, 1000);
  const Eigen::Vector3f head = r.head;
  const Eigen::Vector3f up = up_optical(s);
  int wall = 0, out_of_box = 0;
  float lowest = 0;
  for (std::size_t i = 0; i < r.label.size(); ++i) {
    const std::uint8_t l = r.label[i];
    if (l == kLabelNone || l == kLabelEdge) continue;
    const Eigen::Vector3f& q = c.points[i];
    if (q.z() > 3.2f) ++wall;  // person's back is at ~2.95 m
    const float down = -(q - head).dot(up);
    lowest = std::max(lowest, down);
    if (down > 1.0f + 1e-3f) ++out_of_box;
  }
  EXPECT_EQ(wall, 0);
  EXPECT_EQ(out_of_box, 0);
  EXPECT_GT(lowest, 0.9f);  // the legs are grown down to the bound
}

TEST_F(BodyFixture, LocatesHandElbowShoulderOfExtendedArm) {
  build(Eigen::Vector3d(-0.6, 0.7, 0.15), 0.005);
  ASSERT_TRUE(r.ok);
  ASSERT_GE(r.pointing_arm, 0);
  const Arm& a = r.arms[static_cast<std::size_t>(r.pointing_arm)];
  const Eigen::Vector3f hand = to_optical(s, p.hand), elbow = to_optical(s, p.elbow), sh = to_optical(s, p.shoulder);
  EXPECT_LT((a.hand - hand).norm(), 0.06f) << "hand";
  EXPECT_LT((a.elbow - elbow).norm(), 0.08f) << "elbow";
  EXPECT_LT((a.shoulder - sh).norm(), 0.08f) << "shoulder";
  EXPECT_GT(a.phi_rad, 70 * M_PI / 180);
  EXPECT_GT(r.abdomen_diameter_m, 0.25f);
  EXPECT_LT(r.abdomen_diameter_m, 0.45f);
}

TEST_F(BodyFixture, HangingArmIsNotAPointingArm) {
  build(Eigen::Vector3d::Zero());
  ASSERT_TRUE(r.ok);
  for (const Arm& a : r.arms) EXPECT_LT(a.phi_rad, 35 * M_PI / 180);
}

// The hand of an extended arm is a free end, inside the image (the arm of
// LocatesHandElbowShoulderOfExtendedArm reaches the image border at 2 m).
TEST_F(BodyFixture, ExtendedArmHandIsAFreeEndInsideTheImage) {
  build(Eigen::Vector3d(-0.85, 0.45, 0.2).normalized(), 0.005);
  ASSERT_GE(r.pointing_arm, 0);
  const Arm& a = r.arms[static_cast<std::size_t>(r.pointing_arm)];
  EXPECT_FALSE(a.hand_cut);
  EXPECT_FALSE(a.hand_at_border);
  EXPECT_EQ(a.border_points, 0);
}

// An arm raised so that it leaves the image at the top: its "hand" is at the border.
TEST_F(BodyFixture, ArmLeavingTheImageHasItsHandAtTheBorder) {
  p.pos = Eigen::Vector3d(1.6, 0, 0);
  build(Eigen::Vector3d(-0.15, 0.35, 0.92).normalized(), 0.005);
  ASSERT_GE(r.pointing_arm, 0);
  const Arm& a = r.arms[static_cast<std::size_t>(r.pointing_arm)];
  EXPECT_TRUE(a.hand_at_border);
  EXPECT_GT(a.border_points, 0);
}

// An arm pointing across the body (right hand towards the person's left), the upper arm
// and forearm in front of the chest: the forearm covers the chest's height bins, so the
// torso front must not be measured on it (our extension of the paper's rule: points
// clearly in front of the torso surface are arm points).
TEST_F(BodyFixture, ArmAcrossTheChestIsOneArmWithTheRightHand) {
  p.bent = true;
  p.bent_elbow = p.pos + Eigen::Vector3d(-0.28, 0.20, 1.24);
  p.bent_hand = p.pos + Eigen::Vector3d(-0.32, -0.26, 1.26);
  build(Eigen::Vector3d::Zero(), 0.005);
  ASSERT_TRUE(r.ok);
  ASSERT_GE(r.pointing_arm, 0);
  const Arm& a = r.arms[static_cast<std::size_t>(r.pointing_arm)];
  EXPECT_LT((a.hand - to_optical(s, p.hand)).norm(), 0.08f) << "hand";
  EXPECT_GT(a.phi_rad, 45 * M_PI / 180);
}

// The forearm held across in front of the neck hides it: the growth from the head stops
// at the chin; the body is grown on from the abdomen and the arm is still found.
TEST_F(BodyFixture, ArmInFrontOfTheNeckStillGivesBodyAndArm) {
  p.bent = true;
  p.bent_elbow = p.pos + Eigen::Vector3d(-0.40, 0.22, 1.47);
  p.bent_hand = p.pos + Eigen::Vector3d(-0.45, -0.22, 1.50);
  build(Eigen::Vector3d::Zero(), 0.005);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.body_points, 1000);
  EXPECT_GT(r.abdomen_diameter_m, 0.2f);
  ASSERT_GE(r.pointing_arm, 0);
  const Arm& a = r.arms[static_cast<std::size_t>(r.pointing_arm)];
  EXPECT_LT((a.hand - to_optical(s, p.hand)).norm(), 0.10f) << "hand";
}

// Issue 15, cause (b): at 2-3 m a few pixels without depth (mixed with a background out of
// range) can separate the arm from the torso at the shoulder; the growth from the head
// must step over such a one-pixel gap, else the arm is never part of the body.
TEST_F(BodyFixture, GrowthStepsOverAOnePixelGapAtTheShoulder) {
  p.pos = Eigen::Vector3d(2.3, 0, 0);
  p.arm_dir = Eigen::Vector3d(-0.6, 0.7, 0.15);
  testing::add_person(s, p);
  testing::render(s, kSr4000, f, 0.0);
  // A column without depth across the upper arm, beside the torso.
  const Eigen::Vector3f cut = to_optical(s, p.shoulder + 0.5 * (p.elbow - p.shoulder));
  const int uc = static_cast<int>(std::lround(f.intrinsics.fx * cut.x() / cut.z() + f.intrinsics.cx));
  ASSERT_GT(uc, 0);
  ASSERT_LT(uc, f.intrinsics.width);
  for (int v = 0; v < f.intrinsics.height; ++v) f.depth_m[static_cast<std::size_t>(v) * f.intrinsics.width + uc] = 0.f;
  make_cloud(f, c);
  const Eigen::Vector3f hand = to_optical(s, p.hand);
  auto hand_error = [&](bool bridge) {
    BodyParams bp;
    bp.grow_bridge_invalid = bridge;
    bp.shoulder_bridge_m = 0;  // this test is about the one-pixel bridge alone
    BodySegmenter seg(bp);
    seg.segment(c, f.intrinsics, to_optical(s, p.eye), up_optical(s), r);
    if (!r.ok || r.pointing_arm < 0) return 1e9f;
    return (r.arms[static_cast<std::size_t>(r.pointing_arm)].hand - hand).norm();
  };
  EXPECT_LT(hand_error(true), 0.08f);
  EXPECT_GT(hand_error(false), 0.3f);  // without the bridge: no arm, or a piece that is not the hand
}

// Issue 15: a raised arm 2-3 cm beside the shoulders (background between them, no pixel
// of the arm touches the torso: a narrow chest under broad shoulders) is never grown from
// the head; the shoulder bridge reaches it.
TEST_F(BodyFixture, ShoulderBridgeReachesAnArmBesideTheShoulder) {
  p.pos = Eigen::Vector3d(2.3, 0, 0);
  p.arm_dir = Eigen::Vector3d(-0.3, 0.8, 0.5).normalized();
  testing::add_person(s, p);
  // Move the right arm (the last two capsules) 12 cm outwards: its inner surface is then
  // 2.5 cm beside the shoulder capsule's end.
  const Eigen::Vector3d shift(0, 0.12, 0);
  for (std::size_t k = s.capsules.size() - 2; k < s.capsules.size(); ++k) {
    s.capsules[k].a += shift;
    s.capsules[k].b += shift;
  }
  p.hand += shift;
  testing::render(s, kSr4000, f, 0.0);
  make_cloud(f, c);
  const Eigen::Vector3f hand = to_optical(s, p.hand);
  auto hand_error = [&](double bridge_m) {
    BodyParams bp;
    bp.shoulder_bridge_m = bridge_m;
    BodySegmenter seg(bp);
    seg.segment(c, f.intrinsics, to_optical(s, p.eye), up_optical(s), r);
    if (!r.ok || r.pointing_arm < 0) return 1e9f;
    return (r.arms[static_cast<std::size_t>(r.pointing_arm)].hand - hand).norm();
  };
  EXPECT_GT(hand_error(0.0), 0.3f);  // without the bridge: no arm
  EXPECT_LT(hand_error(BodyParams{}.shoulder_bridge_m), 0.08f);
}

// Issue 15: dark clothing at range loses the upper arm's pixels to the amplitude
// threshold; what remains of a raised arm beside the shoulders begins 10+ cm from the
// torso with only pixels without depth in between. The shoulder bridge's length through
// pixels with depth (8 cm) does not reach it; through pixels without depth it does.
TEST_F(BodyFixture, ShoulderBridgeCrossesPixelsWithoutDepth) {
  p.pos = Eigen::Vector3d(2.3, 0, 0);
  p.arm_dir = Eigen::Vector3d(-0.3, 0.8, 0.5).normalized();
  testing::add_person(s, p);
  const Eigen::Vector3d shift(0, 0.12, 0);  // as above: the arm 2.5 cm beside the shoulder
  for (std::size_t k = s.capsules.size() - 2; k < s.capsules.size(); ++k) {
    s.capsules[k].a += shift;
    s.capsules[k].b += shift;
  }
  p.shoulder += shift;
  p.hand += shift;
  testing::render(s, kSr4000, f, 0.0);
  // No depth on the upper arm's first 12 cm (and on the background beside it).
  const Eigen::Isometry3d cam = testing::camera_pose(s);
  int dropped = 0;
  for (int v = 0; v < f.intrinsics.height; ++v)
    for (int u = 0; u < f.intrinsics.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * f.intrinsics.width + u;
      const float z = f.depth_m[i];
      if (!(z > 0.f)) continue;
      const Eigen::Vector3d q(((u - f.intrinsics.cx) / f.intrinsics.fx) * z, ((v - f.intrinsics.cy) / f.intrinsics.fy) * z, z);
      const Eigen::Vector3d w = cam * q;
      const Eigen::Vector3d d = w - p.shoulder;
      const double along = d.dot(p.arm_dir);
      if (along > -0.02 && along < 0.12 && (d - along * p.arm_dir).norm() < 0.08) {
        f.depth_m[i] = 0.f;
        ++dropped;
      }
    }
  ASSERT_GT(dropped, 10);
  make_cloud(f, c);
  const Eigen::Vector3f hand = to_optical(s, p.hand);
  auto hand_error = [&](double no_depth_m) {
    BodyParams bp;
    bp.shoulder_bridge_no_depth_m = no_depth_m;
    BodySegmenter seg(bp);
    seg.segment(c, f.intrinsics, to_optical(s, p.eye), up_optical(s), r);
    if (!r.ok || r.pointing_arm < 0) return 1e9f;
    return (r.arms[static_cast<std::size_t>(r.pointing_arm)].hand - hand).norm();
  };
  EXPECT_GT(hand_error(0.0), 0.3f);  // the bridge through pixels with depth only: no arm
  EXPECT_LT(hand_error(0.20), 0.08f);  // off by default (no gain on the population, docs/eval/pointing.md)
}

TEST(HeadCentroid, RejectsBackgroundInFaceBox) {
  SynthScene s;
  s.wall_x_m = 3.0;
  SynthPerson p;
  testing::add_person(s, p);
  hal::TofFrame f;
  testing::render(s, kSr4000, f);
  Cloud c;
  make_cloud(f, c);
  HeadTracker ht(HeadParams{}, "", "");
  // A box twice the head's size, so half of it is wall.
  const Eigen::Vector3f h = (testing::camera_pose(s).inverse() * p.head).cast<float>();
  const int u = static_cast<int>(kSr4000.fx * h.x() / h.z() + kSr4000.cx);
  const int v = static_cast<int>(kSr4000.fy * h.y() / h.z() + kSr4000.cy);
  const int half = static_cast<int>(kSr4000.fx * 0.2 / h.z());
  Eigen::Vector3f m;
  int n = 0;
  ASSERT_TRUE(ht.centroid_from_box(c, cv::Rect(u - half, v - half, 2 * half, 2 * half), m, n));
  EXPECT_LT((m - h).norm(), 0.12f);
  EXPECT_LT(m.z(), 2.0f);  // on the face, not pulled towards the wall
}

// Issue 15: while no head is found, every other face search runs at the far scale (a face
// at head.max_range_m >= far_face_px_at_max_range px); with it off, always at `upsample`.
TEST(HeadTracker, EveryOtherSearchWithoutAHeadRunsAtTheFarScale) {
  SynthScene s;
  s.wall_x_m = 3.0;  // a wall, nobody: no face is found
  hal::TofFrame f;
  testing::render(s, kSr4000, f);
  Cloud c;
  make_cloud(f, c);
  const Eigen::Vector3f up = up_optical(s);
  const CascadePaths cascades = default_cascades();
  auto scales = [&](int far_px) {
    HeadParams hp;
    hp.search_every_frames = 1;
    hp.far_face_px_at_max_range = far_px;
    HeadTracker ht(hp, cascades.frontal, "");
    std::vector<double> sc;
    for (int k = 0; k < 4; ++k) {
      EXPECT_FALSE(ht.update(f, c, up).valid);
      sc.push_back(ht.last_search_scale());
    }
    return sc;
  };
  const double base = HeadParams{}.upsample;
  const double far = 24 * HeadParams{}.max_range_m / (kSr4000.fx * 0.16);  // head.cpp's nominal 16 cm face
  ASSERT_GT(far, base);
  const std::vector<double> on = scales(24), off = scales(0);
  ASSERT_EQ(on.size(), 4u);
  EXPECT_NEAR(on[0], base, 1e-9);
  EXPECT_NEAR(on[1], far, 1e-6);
  EXPECT_NEAR(on[2], base, 1e-9);
  EXPECT_NEAR(on[3], far, 1e-6);
  for (double x : off) EXPECT_NEAR(x, base, 1e-9);
}

TEST(HeadTracker, FollowsMovingHeadIn3D) {
  HeadTracker ht(HeadParams{}, "", "");
  SynthPerson p;
  Eigen::Vector3f up;
  for (int k = 0; k < 20; ++k) {
    SynthScene s;
    p.pos = Eigen::Vector3d(2.0, -0.3 + 0.02 * k, 0);
    testing::add_person(s, p);
    hal::TofFrame f;
    testing::render(s, kSr4000, f);
    Cloud c;
    make_cloud(f, c);
    up = up_optical(s);
    if (k == 0) ht.seed(to_optical(s, p.eye));
    const HeadState& st = ht.update(f, c, up);
    ASSERT_TRUE(st.valid) << k;
    EXPECT_FALSE(st.stale) << k;
    EXPECT_LT((st.centroid - to_optical(s, p.eye)).norm(), 0.08f) << k;
  }
}

// A tracked head below the plausible face height (as a false face on the torso of a tall
// person whose face is above the image would be) is dropped once the camera height is
// known; with the height plausible, or unknown, it is kept.
TEST(HeadTracker, DropsHeadsBelowThePlausibleFaceHeight) {
  SynthPerson p;
  SynthScene s;
  p.pos = Eigen::Vector3d(2.0, 0.0, 0);
  testing::add_person(s, p);
  hal::TofFrame f;
  testing::render(s, kSr4000, f);
  Cloud c;
  make_cloud(f, c);
  const Eigen::Vector3f up = up_optical(s);
  const float cam_h = static_cast<float>(testing::camera_pose(s).translation().z());
  HeadParams hp;
  hp.max_lost_frames = 0;
  {
    HeadTracker ht(hp, "", "");
    ht.set_camera_height(cam_h);
    ht.seed(to_optical(s, p.eye));
    EXPECT_TRUE(ht.update(f, c, up).valid) << "the real head, " << p.eye.z() << " m high";
  }
  hp.min_face_height_m = p.eye.z() + 0.1;  // the head itself is now too low
  {
    HeadTracker ht(hp, "", "");
    ht.set_camera_height(cam_h);
    ht.seed(to_optical(s, p.eye));
    EXPECT_FALSE(ht.update(f, c, up).valid);
  }
  {
    HeadTracker ht(hp, "", "");  // no camera height: no check
    ht.seed(to_optical(s, p.eye));
    EXPECT_TRUE(ht.update(f, c, up).valid);
  }
}

}  // namespace
}  // namespace att::core::pointing
