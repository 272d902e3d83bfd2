// The gesture stage alone, on fake edges: which ToF frames are processed (someone
// worth gestures near), the skip-to-latest hand-off, targets and a rebuilt showing
// pipeline swapped in between frames.
#include "daemon/stages/gesture.hpp"

#include <gtest/gtest.h>

namespace att::daemon {
namespace {

using namespace std::chrono_literals;
using core::people::TrackState;

struct Rig {
  Doorbell bell;
  SampleQueue<hal::TofFrame> tof{"tof", 3, OverflowPolicy::kSkipToLatest};
  LatestBox<core::people::Tracks> tracks;
  LatestBox<hal::Odometry> odom;
  hal::JointHistory joints;
  Mailbox<std::vector<Target>> targets;
  Mailbox<std::unique_ptr<core::showing::ShowingPipeline>> showing;
  OutputStream out;
  SinkPort* sink = &out.add_sink("test", topics({Topic::kEvents}));
  LatestBox<GestureFocus> focus;
  GestureStage::Params params;
  std::unique_ptr<GestureStage> stage;

  explicit Rig(std::unique_ptr<core::showing::ShowingPipeline> show = nullptr) {
    GestureStage::Config c;
    c.max_image_pixels = 176 * 144;
    stage = std::make_unique<GestureStage>(
        GestureStage::Edges{bell, &tof, nullptr, tracks, odom, joints, targets, showing, out.event_source("gesture"),
                            focus},
        params, c, nullptr, std::move(show));
  }
  void frame(hal::Time stamp) {
    hal::TofFrame& f = tof.acquire();
    f.header.stamp = stamp;
    f.intrinsics = hal::intrinsics_from_fov(176, 144, 43.6, 34.6);
    f.depth_m.assign(176 * 144, 0.f);
    f.amplitude.assign(176 * 144, 0.f);
    tof.publish();
  }
  static core::people::Track track(TrackState state, double x, hal::Duration age, double rate, hal::Time now) {
    core::people::Track t;
    t.id = 3;
    t.state = state;
    t.stamp = now;
    t.first_seen = now - age;
    t.detection_rate = rate;
    t.position_base_m = t.position_odom_m = {x, 0.0};
    return t;
  }
};

TEST(GestureStage, WorthGesturesNeedsAPersonOrALastingCandidateWithinFourMetres) {
  const hal::Time now = hal::time_from_seconds(50);
  EXPECT_TRUE(worth_gestures(Rig::track(TrackState::kVerified, 2.0, 0s, 0.0, now)));
  EXPECT_FALSE(worth_gestures(Rig::track(TrackState::kVerified, 4.5, 10s, 1.0, now)));
  EXPECT_FALSE(worth_gestures(Rig::track(TrackState::kCandidate, 2.0, 500ms, 1.0, now)));  // too young
  EXPECT_FALSE(worth_gestures(Rig::track(TrackState::kCandidate, 2.0, 2s, 0.1, now)));     // rarely detected
  EXPECT_TRUE(worth_gestures(Rig::track(TrackState::kCandidate, 2.0, 2s, 0.5, now)));
}

TEST(GestureStage, FramesAreReleasedUnreadWhileNobodyIsNear) {
  Rig r;
  const hal::Time t = hal::time_from_seconds(50);
  for (int k = 0; k < 10; ++k) {  // more frames than slots: each is handed back
    r.frame(t + k * 33ms);
    r.stage->step(t + k * 33ms);
  }
  EXPECT_EQ(r.stage->stats().frames.load(), 0u);
  EXPECT_EQ(r.tof.counters().popped, 10u);
  EXPECT_EQ(r.tof.counters().dropped, 0u);

  r.tracks.write({Rig::track(TrackState::kVerified, 2.0, 5s, 1.0, t)});
  r.frame(t + 1s);
  r.frame(t + 1s + 33ms);  // skip-to-latest: only the newest is processed
  r.stage->step(t + 1s + 40ms);
  EXPECT_EQ(r.stage->stats().frames.load(), 1u);
  EXPECT_EQ(r.tof.counters().skipped, 1u);

  r.tracks.write({Rig::track(TrackState::kVerified, 4.5, 5s, 1.0, t)});  // walked away
  r.frame(t + 2s);
  r.stage->step(t + 2s);
  EXPECT_EQ(r.stage->stats().frames.load(), 1u);
}

TEST(GestureStage, ARebuiltShowingPipelineIsSwappedInBetweenFrames) {
  Rig r(std::make_unique<core::showing::ShowingPipeline>(core::showing::ShowingParams{},
                                                          core::showing::ObjectDatabase{}));
  const hal::Time t = hal::time_from_seconds(50);
  r.tracks.write({Rig::track(TrackState::kVerified, 2.0, 5s, 1.0, t)});
  r.frame(t);
  r.stage->step(t);
  EXPECT_EQ(r.stage->stats().showing_swaps.load(), 0u);
  r.showing.post(std::make_unique<core::showing::ShowingPipeline>(core::showing::ShowingParams{},
                                                                   core::showing::ObjectDatabase{}));
  r.showing.post(nullptr);  // a later empty post replaces it: nothing to swap
  r.stage->step(t + 33ms);
  EXPECT_EQ(r.stage->stats().showing_swaps.load(), 0u);
  r.showing.post(std::make_unique<core::showing::ShowingPipeline>(core::showing::ShowingParams{},
                                                                   core::showing::ObjectDatabase{}));
  r.frame(t + 66ms);
  r.stage->step(t + 66ms);
  EXPECT_EQ(r.stage->stats().showing_swaps.load(), 1u);
  EXPECT_EQ(r.stage->stats().frames.load(), 2u);
  // an empty room's frame is no gesture: no event, no focus
  std::size_t events = 0;
  r.sink->drain_events([&](const Event&) { ++events; });
  EXPECT_EQ(events, 0u);
  EXPECT_EQ(r.focus.writes(), 0u);
}

}  // namespace
}  // namespace att::daemon
