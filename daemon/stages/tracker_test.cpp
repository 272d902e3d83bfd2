// The tracker stage alone, on fake edges: laser merging by stamp, person events with
// sequence numbers into a sink, verifications from the vision edge.
#include "daemon/stages/tracker.hpp"

#include <gtest/gtest.h>

#include "core/people/synthetic_scan.hpp"

namespace att::daemon {
namespace {

using namespace std::chrono_literals;

struct Rig {
  Doorbell bell;
  SampleQueue<hal::LaserScan> low{"low", 4, OverflowPolicy::kDropNewest};
  SampleQueue<hal::LaserScan> high{"high", 4, OverflowPolicy::kDropNewest};
  SampleQueue<hal::Odometry> odom{"odom", 4, OverflowPolicy::kDropNewest};
  EventRing<VerifiedTrack> verifications{8};
  LatestBox<std::uint32_t> viewed{0};
  LatestBox<core::people::Tracks> tracks;
  OutputStream out;
  SinkPort* sink = &out.add_sink("test", topics({Topic::kEvents, Topic::kTracks}));
  std::unique_ptr<TrackerStage> stage;

  explicit Rig(bool with_low = true) {
    stage = std::make_unique<TrackerStage>(
        TrackerStage::Edges{bell, with_low ? &low : nullptr, &high, &odom, verifications, viewed, {&tracks},
                            &out.tracks(), out.event_source("tracker")},
        TrackerStage::Algorithms());
  }
  static void put(SampleQueue<hal::LaserScan>& q, hal::Time stamp, const hal::LaserScan& scan = empty_scan()) {
    hal::LaserScan& s = q.acquire();
    s = scan;
    s.header.stamp = stamp;
    q.publish();
  }
  static hal::LaserScan empty_scan() { return core::people::synth::render_utm30({}, 0.0, 1); }
  std::vector<Event> events() {
    std::vector<Event> ev;
    sink->drain_events([&](const Event& e) { ev.push_back(e); });
    return ev;
  }
};

TEST(TrackerStage, PairsScansWithinTheWindowAndWaitsForTheLateLaser) {
  Rig r;
  const hal::Time t0 = hal::time_from_seconds(100);
  // a lone low scan waits for the high one...
  Rig::put(r.low, t0);
  r.stage->step(hal::Clock::now());
  EXPECT_EQ(r.stage->updates(), 0u);
  // ...and is one update with it when it comes within the pair window
  Rig::put(r.high, t0 + 5ms);
  r.stage->step(hal::Clock::now());
  EXPECT_EQ(r.stage->updates(), 1u);
  EXPECT_EQ(r.tracks.writes(), 1u);
  // scans 40 ms apart are two updates: the older at once, the newer after the merge wait
  Rig::put(r.low, t0 + 25ms);
  Rig::put(r.high, t0 + 65ms);
  r.stage->step(hal::Clock::now());
  EXPECT_EQ(r.stage->updates(), 2u);
  r.stage->step(hal::Clock::now() + TrackerStage::kMergeWait + 1ms);
  EXPECT_EQ(r.stage->updates(), 3u);
  EXPECT_EQ(r.low.counters().popped, 2u);
  EXPECT_EQ(r.high.counters().popped, 2u);
}

TEST(TrackerStage, WithoutTheOtherLaserEveryScanIsProcessedAtOnce) {
  Rig r(/*with_low=*/false);
  for (int k = 0; k < 3; ++k) Rig::put(r.high, hal::time_from_seconds(1.0 + 0.025 * k));
  r.stage->step(hal::Clock::now());
  EXPECT_EQ(r.stage->updates(), 3u);
}

TEST(TrackerStage, PersonAppearsIsVerifiedAndIsLostWithSequencedEvents) {
  Rig r(/*with_low=*/false);
  core::people::synth::World w;
  w.ellipses.push_back({{2.0, 0.5}, 0.125, 0.2, 0.0});
  const hal::LaserScan person = core::people::synth::render_utm30(w, 0.005, 3);
  double t = 1.0;
  auto feed = [&](const hal::LaserScan& scan, double seconds) {
    for (; seconds > 0; seconds -= 0.025, t += 0.025) {
      Rig::put(r.high, hal::time_from_seconds(t), scan);
      r.stage->step(hal::Clock::now());
    }
  };
  feed(person, 1.0);
  std::vector<Event> ev = r.events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, EventKind::kPersonAppeared);
  EXPECT_NEAR(ev[0].x_m, 2.0, 0.15);
  EXPECT_NEAR(ev[0].y_m, 0.5, 0.15);
  const std::uint32_t id = ev[0].person_id;
  ASSERT_TRUE(r.sink->tracks()->update());
  ASSERT_EQ(r.sink->tracks()->read().size(), 1u);
  EXPECT_EQ(r.sink->tracks()->read()[0].id, id);

  r.verifications.push({id, hal::time_from_seconds(t), 1.7});
  feed(person, 0.1);
  ev = r.events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, EventKind::kPersonVerified);
  EXPECT_EQ(ev[0].person_id, id);

  feed(Rig::empty_scan(), 5.0);  // gone: longer than any coast limit without support
  ev = r.events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, EventKind::kPersonLost);
  EXPECT_EQ(ev[0].person_id, id);
  EXPECT_EQ(ev[0].seq, 3u);  // appeared 1, verified 2, lost 3
  EXPECT_TRUE(r.tracks.latest().empty());
}

}  // namespace
}  // namespace att::daemon
