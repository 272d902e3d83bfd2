// The gaze stage alone, on fake edges: scheduler aim, look_at overrides from the
// socket's ring, the gesture focus, live parameters and the viewed-track report.
#include "daemon/stages/gaze.hpp"

#include <gtest/gtest.h>

namespace att::daemon {
namespace {

using namespace std::chrono_literals;

struct Rig {
  LatestBox<core::people::Tracks> tracks;
  LatestBox<hal::Odometry> odom;
  LatestBox<hal::JointStates> joints;
  LatestBox<GestureFocus> focus;
  EventRing<LookAt> look_at{4};
  LatestBox<hal::JointCommand> command;
  LatestBox<std::uint32_t> viewed{0};
  GazeStage::Params params;
  std::unique_ptr<GazeStage> stage;
  core::gaze::GazeParams p;

  Rig() {
    p.dwell_s = 0.2;
    params.write(p);
    stage = std::make_unique<GazeStage>(
        GazeStage::Edges{tracks, odom, joints, focus, look_at, command, viewed}, params,
        core::gaze::GazeScheduler(p, hal::RobotGeometry{}), 20ms);
  }
  static core::people::Track person(std::uint32_t id, double x, double y, hal::Time t) {
    core::people::Track tr;
    tr.id = id;
    tr.state = core::people::TrackState::kVerified;
    tr.stamp = t;
    tr.first_seen = t - 5s;
    tr.last_detected = t;
    tr.position_odom_m = tr.position_base_m = {x, y};
    tr.face_height_m = 1.6;
    tr.detection_rate = 1.0;
    return tr;
  }
  /// Horizontal aim of the command: torso yaw + neck pan.
  double yaw() {
    const hal::JointCommand& c = command.latest();
    return c.target_rad[0] + c.target_rad[1];
  }
};

TEST(GazeStage, AimsAtTheOnlyPersonAndStampsTheCommand) {
  Rig r;
  const hal::Time t = hal::time_from_seconds(10);
  r.tracks.write({Rig::person(7, 2.0, 2.0, t)});  // 45 deg to the left
  const auto d = r.stage->step(t);
  EXPECT_EQ(d.target, std::optional<std::uint32_t>(7u));
  EXPECT_EQ(r.command.writes(), 1u);
  EXPECT_NEAR(r.yaw(), M_PI / 4, 0.05);
  EXPECT_EQ(r.command.read().header.stamp, t);
}

TEST(GazeStage, LookAtFromTheSocketOverridesAndCancelReturns) {
  Rig r;
  const hal::Time t = hal::time_from_seconds(10);
  r.tracks.write({Rig::person(7, 2.0, 2.0, t)});
  LookAt la;
  la.kind = LookAt::Kind::kPoint;
  la.point[0] = 2.0, la.point[1] = -2.0, la.point[2] = 1.5;  // 45 deg to the right
  la.duration_s = 5;
  ASSERT_TRUE(r.look_at.push(la));
  r.stage->step(t);
  EXPECT_NEAR(r.yaw(), -M_PI / 4, 0.05);
  la.kind = LookAt::Kind::kCancel;
  ASSERT_TRUE(r.look_at.push(la));
  r.stage->step(t + 20ms);
  EXPECT_NEAR(r.yaw(), M_PI / 4, 0.05);
}

TEST(GazeStage, GestureFocusHoldsUntilItsTimeThenTheSchedulerResumes) {
  Rig r;
  const hal::Time t = hal::time_from_seconds(10);
  r.tracks.write({Rig::person(7, 2.0, 2.0, t)});
  GestureFocus f;
  f.active = true;
  f.person = 7;
  f.head_odom_m = {2.0, 0.0, 1.6};  // straight ahead
  f.hand_odom_m = {1.8, 0.1, 1.2};
  f.until = t + 1s;
  r.focus.write(f);
  const auto d = r.stage->step(t);
  EXPECT_EQ(d.mode, core::gaze::GazeDecision::Mode::kGesture);
  EXPECT_EQ(r.stage->stats().gesture_steps.load(), 1u);
  EXPECT_LT(std::abs(r.yaw()), 0.3);
  const auto later = r.stage->step(t + 1100ms);  // focus expired
  EXPECT_NE(later.mode, core::gaze::GazeDecision::Mode::kGesture);
  EXPECT_EQ(r.stage->stats().gesture_steps.load(), 1u);
}

TEST(GazeStage, LiveParametersApplyBeforeTheNextStep) {
  Rig r;
  const hal::Time t = hal::time_from_seconds(10);
  r.tracks.write({Rig::person(7, 2.0, 2.0, t)});
  r.stage->step(t);
  EXPECT_NEAR(r.yaw(), M_PI / 4, 0.05);
  core::gaze::GazeParams far = r.p;
  far.max_range_m = 1.0;  // the person (2.8 m) is now out of range: look ahead
  r.params.write(far);
  const auto d = r.stage->step(t + 300ms);  // the next choice, after the 0.2 s dwell
  EXPECT_FALSE(d.target.has_value());
  EXPECT_NEAR(r.yaw(), 0.0, 0.05);
}

TEST(GazeStage, ReportsTheViewedTrackToTheTracker) {
  Rig r;
  hal::Time t = hal::time_from_seconds(10);
  r.tracks.write({Rig::person(7, 2.0, 0.0, t)});
  for (int k = 0; k < 50 && r.viewed.writes() == 0; ++k, t += 20ms) r.stage->step(t);  // dwell 0.2 s
  ASSERT_EQ(r.viewed.writes(), 1u);
  EXPECT_EQ(r.viewed.latest(), 7u);
}

}  // namespace
}  // namespace att::daemon
