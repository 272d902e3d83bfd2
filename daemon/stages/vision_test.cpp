// The vision stage alone, on fake edges: which tracks the verifier searches and how
// often it runs (verify.rate_hz through the stage's parameter box).
#include "daemon/stages/vision.hpp"

#include <gtest/gtest.h>

namespace att::daemon {
namespace {

using namespace std::chrono_literals;

struct Rig {
  Doorbell bell;
  SampleQueue<hal::ColourImage> colour{"colour", 2, OverflowPolicy::kSkipToLatest};
  LatestBox<core::people::Tracks> tracks;
  hal::JointHistory joints;
  EventRing<VerifiedTrack> verifications{8};
  VisionStage::Params params;
  hal::RobotGeometry geometry;
  std::unique_ptr<VisionStage> stage;

  explicit Rig(double rate_hz) {
    params.write({rate_hz});
    stage = std::make_unique<VisionStage>(VisionStage::Edges{bell, &colour, tracks, joints, verifications}, params,
                                          std::make_unique<core::verify::Verifier>(), geometry);
  }
  void image(hal::Time stamp) {
    hal::ColourImage& c = colour.acquire();
    c.header.stamp = stamp;
    c.intrinsics = hal::intrinsics_from_fov(160, 120, 60.0);
    c.bgr.assign(160 * 120 * 3, 128);  // a grey wall: nobody to verify
    colour.publish();
  }
  static core::people::Track track(hal::Time t, hal::Duration since_detected) {
    core::people::Track tr;
    tr.id = 5;
    tr.stamp = t;
    tr.last_detected = t - since_detected;
    tr.position_odom_m = tr.position_base_m = {2.0, 0.0};
    return tr;
  }
};

TEST(VisionStage, SearchesOnlyTracksALaserSawRecentlyAndAtMostAtTheLiveRate) {
  Rig r(/*rate_hz=*/2.0);
  hal::Time t = hal::time_from_seconds(20);
  r.image(t);
  r.stage->step(t);  // no tracks: nothing to search
  EXPECT_EQ(r.stage->stats().verifier_runs.load(), 0u);
  r.tracks.write({Rig::track(t, 1s)});  // coasting for 1 s: nobody where it is
  r.image(t + 33ms);
  r.stage->step(t + 33ms);
  EXPECT_EQ(r.stage->stats().verifier_runs.load(), 0u);
  r.tracks.write({Rig::track(t, 50ms)});
  r.image(t + 66ms);
  r.stage->step(t + 66ms);
  EXPECT_EQ(r.stage->stats().verifier_runs.load(), 1u);
  r.image(t + 300ms);  // within 1 / 2 Hz of the last run
  r.stage->step(t + 300ms);
  EXPECT_EQ(r.stage->stats().verifier_runs.load(), 1u);
  r.image(t + 600ms);
  r.stage->step(t + 600ms);
  EXPECT_EQ(r.stage->stats().verifier_runs.load(), 2u);
  r.params.write({0.0});  // live: every frame
  r.image(t + 633ms);
  r.stage->step(t + 633ms);
  EXPECT_EQ(r.stage->stats().verifier_runs.load(), 3u);
  VerifiedTrack v;
  EXPECT_FALSE(r.verifications.pop(v));  // a grey wall has no face
  EXPECT_EQ(r.colour.counters().popped, 6u);
}

}  // namespace
}  // namespace att::daemon
