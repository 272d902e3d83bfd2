#include "core/pointing/pointing_pipeline.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "core/pointing/testing/synthetic.hpp"

namespace att::core::pointing {
namespace {

using testing::SynthPerson;
using testing::SynthScene;

// An animated synthetic person: arm hanging, raised towards `dir`, held, lowered.
struct Animation {
  Eigen::Vector3d dir;
  int rest0 = 15, prep = 12, hold = 30, retr = 12, rest1 = 15;
  int total() const { return rest0 + prep + hold + retr + rest1; }
  Eigen::Vector3d arm_at(int k) const {
    const Eigen::Vector3d down = Eigen::Vector3d(0, 0.05, -1).normalized();
    double a = 0;
    if (k < rest0) a = 0;
    else if (k < rest0 + prep) a = double(k - rest0 + 1) / prep;
    else if (k < rest0 + prep + hold) a = 1;
    else if (k < rest0 + prep + hold + retr) a = 1 - double(k - rest0 - prep - hold + 1) / retr;
    const Eigen::Vector3d d = (1 - a) * down + a * dir;
    return d.normalized();
  }
};

TEST(PointingPipeline, SyntheticGestureGivesOneGestureWithTheRightTarget) {
  const hal::Intrinsics in = testing::intrinsics(176, 144, 43.6, 34.6);
  Animation anim;
  anim.dir = Eigen::Vector3d(-0.45, 0.8, 0.25).normalized();
  // The target lies on the eye-hand line of the held pose.
  SynthPerson held;
  held.arm_dir = anim.dir;
  {
    SynthScene tmp;
    testing::add_person(tmp, held);
  }
  const Eigen::Vector3d eh = (held.hand - held.eye).normalized();
  const std::vector<Target> targets = {{"right", held.eye + 2.5 * eh},
                                       {"left", held.eye + 2.5 * Eigen::Vector3d(-0.4, -0.9, 0.1).normalized()},
                                       {"floor", {1.0, 0.5, 0.0}}};
  PointingPipeline pp(PointingParams{}, PhaseHmm::default_model(), CascadePaths{});
  pp.set_targets(targets);
  int gestures = 0;
  std::string name;
  double dist = 1e9;
  for (int k = 0; k < anim.total(); ++k) {
    SynthScene s;
    SynthPerson p;
    p.arm_dir = anim.arm_at(k);
    testing::add_person(s, p);
    hal::TofFrame f;
    testing::render(s, in, f, 0.004, static_cast<unsigned>(k + 1));
    f.header.stamp = hal::time_from_seconds(k / 30.0);
    f.header.seq = static_cast<std::uint64_t>(k);
    const Eigen::Isometry3d pose = testing::camera_pose(s);
    if (k == 0) pp.seed_head(p.eye, pose);
    if (auto g = pp.process(f, pose)) {
      ++gestures;
      name = g->target.name;
      dist = g->target.distance_m;
      EXPECT_GE(k, anim.rest0 + anim.prep - 3);
      EXPECT_LT(k, anim.rest0 + anim.prep + anim.hold);
      // The eye-hand ray is close to the true eye-hand line.
      EXPECT_LT(std::acos(std::clamp(g->eye_hand.direction.dot(eh), -1.0, 1.0)) * 180 / M_PI, 8.0);
    }
    if (k == anim.rest0 + anim.prep + 5) {
      EXPECT_TRUE(pp.last().arm_ok);
      const std::string path = ::testing::TempDir() + "/pointing_debug.png";
      EXPECT_TRUE(pp.write_debug_png(path));
      std::remove(path.c_str());
    }
  }
  EXPECT_EQ(gestures, 1);
  EXPECT_EQ(name, "right");
  EXPECT_LT(dist, 0.35);
}

TEST(PointingPipeline, ThrowsOnMissingFiles) {
  EXPECT_THROW(PointingPipeline(PointingParams{}, "/nonexistent/model.yaml", CascadePaths{}), std::runtime_error);
  EXPECT_THROW(PointingPipeline(PointingParams{}, "", CascadePaths{"/nonexistent/cascade.xml", ""}), std::runtime_error);
}

TEST(PointingPipeline, NoHeadNoGesture) {
  const hal::Intrinsics in = testing::intrinsics(176, 144, 43.6, 34.6);
  SynthScene s;
  hal::TofFrame f;
  testing::render(s, in, f);
  PointingPipeline pp(PointingParams{}, "", default_cascades());
  for (int k = 0; k < 5; ++k) {
    f.header.stamp = hal::time_from_seconds(k / 30.0);
    EXPECT_FALSE(pp.process(f, testing::camera_pose(s)).has_value());
    EXPECT_FALSE(pp.last().head.valid);
  }
}

}  // namespace
}  // namespace att::core::pointing
