#include "daemon/output.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace att::daemon {
namespace {

Event person(std::uint32_t id) {
  Event e;
  e.kind = EventKind::kPersonAppeared;
  e.person_id = id;
  return e;
}

TEST(OutputStream, EventsFanOutToEverySinkInSequenceOrderAndASlowSinkOnlyLosesItsOwn) {
  SinkDepths d;
  d.events = 4;
  OutputStream out(d);
  SinkPort& fast = out.add_sink("fast", topics({Topic::kEvents}));
  SinkPort& slow = out.add_sink("slow", topics({Topic::kEvents}));
  SinkPort& none = out.add_sink("tracks-only", topics({Topic::kTracks}));
  EventOut& a = out.event_source("a");
  EventOut& b = out.event_source("b");
  std::vector<std::uint64_t> seen;
  for (std::uint32_t i = 0; i < 6; ++i) {
    (i % 2 ? b : a).publish(person(i));
    fast.drain_events([&](const Event& e) { seen.push_back(e.seq); });
  }
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6}));
  // the slow sink never drained: 3 per source fit... 4 slots per source ring, 3 events each
  std::vector<std::uint64_t> late;
  for (std::uint32_t i = 0; i < 4; ++i) a.publish(person(10 + i));  // a: 3 + 4 > 4 slots
  slow.drain_events([&](const Event& e) { late.push_back(e.seq); });
  EXPECT_EQ(late, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6, 7}));  // b 2,4,6; a 1,3,5,7 (8..10 lost)
  auto count = [](const SinkPort& s, Topic t) {
    for (const auto& c : s.counters()) {
      if (c.topic == t) return c;
    }
    return SinkPort::TopicCounters{t};
  };
  EXPECT_EQ(count(slow, Topic::kEvents).dropped, 3u);
  EXPECT_EQ(count(slow, Topic::kEvents).published, 10u);
  EXPECT_EQ(count(fast, Topic::kEvents).dropped, 0u);
  EXPECT_EQ(slow.event_counters("a").dropped, 3u);
  EXPECT_EQ(slow.event_counters("b").dropped, 0u);
  EXPECT_TRUE(none.counters().size() == 1 && none.counters()[0].topic == Topic::kTracks);
  EXPECT_EQ(out.events_published(), 10u);
}

TEST(OutputStream, SinksAreAddedBeforeTheSourcesAndHaveUniqueNames) {
  OutputStream out;
  out.add_sink("x", topics({Topic::kEvents}));
  EXPECT_THROW(out.add_sink("x", topics({Topic::kTracks})), std::logic_error);
  out.event_source("a");
  EXPECT_THROW(out.add_sink("y", topics({Topic::kEvents})), std::logic_error);
}

TEST(OutputStream, LatestTopicsCountWhatASinkNeverRead) {
  OutputStream out;
  SinkPort& s = out.add_sink("s", topics({Topic::kTracks, Topic::kOdometry}));
  EXPECT_EQ(s.joints(), nullptr);
  hal::Odometry o;
  for (int i = 1; i <= 5; ++i) {
    o.x_m = i;
    out.odometry().publish(o);
  }
  ASSERT_TRUE(s.odometry()->update());
  EXPECT_EQ(s.odometry()->read().x_m, 5);
  EXPECT_EQ(s.odometry()->missed(), 4u);
  EXPECT_FALSE(s.odometry()->update());
}

TEST(OutputStream, ASinkCanAskForDeeperSampleQueuesThanTheDefault) {
  // the recorder buffers a stall of its thread (record.queue_depth); the others keep the
  // stream's depth
  SinkDepths d;
  d.samples = 2;
  d.max_laser_beams = 16;
  OutputStream out(d);
  SinkPort& deep = out.add_sink("record", topics({Topic::kScanLow}), 8);
  SinkPort& plain = out.add_sink("live", topics({Topic::kScanLow}));
  hal::LaserScan scan;
  scan.ranges_m.assign(16, 1.5f);
  for (int i = 0; i < 10; ++i) out.scans(Topic::kScanLow).publish(scan);
  EXPECT_EQ(deep.scans(Topic::kScanLow)->counters().dropped, 2u);
  EXPECT_EQ(plain.scans(Topic::kScanLow)->counters().dropped, 8u);
  int held = 0;
  while (deep.scans(Topic::kScanLow)->pop()) {
    deep.scans(Topic::kScanLow)->release();
    ++held;
  }
  EXPECT_EQ(held, 8);
}

TEST(OutputStream, LatestTopicsRingOnlyTheSinksThatAskAndCarryTheirPublishTime) {
  OutputStream out;
  SinkPort& woken = out.add_sink("woken", topics({Topic::kTracks, Topic::kOdometry}));
  SinkPort& polled = out.add_sink("polled", topics({Topic::kTracks, Topic::kOdometry}));
  woken.wake_on(topics({Topic::kTracks, Topic::kJoints}));  // joints not consumed: ignored
  EXPECT_TRUE(woken.tracks()->wakes());
  EXPECT_FALSE(woken.odometry()->wakes());
  EXPECT_FALSE(polled.tracks()->wakes());
  out.odometry().publish(hal::Odometry{});
  EXPECT_FALSE(woken.bell().wait(std::chrono::milliseconds(0)));  // odometry does not ring it
  core::people::Tracks tracks(2);
  tracks[1].id = 7;
  const hal::Time before = hal::Clock::now();
  std::thread producer([&] { out.tracks().publish(tracks); });
  EXPECT_TRUE(woken.bell().wait(std::chrono::seconds(10)));  // woken by the publish itself
  producer.join();
  const hal::Time after = hal::Clock::now();
  EXPECT_FALSE(polled.bell().wait(std::chrono::milliseconds(0)));
  ASSERT_TRUE(woken.tracks()->update());
  EXPECT_EQ(woken.tracks()->read().at(1).id, 7u);
  EXPECT_GE(woken.tracks()->published_at(), before);
  EXPECT_LE(woken.tracks()->published_at(), after);
  ASSERT_TRUE(polled.tracks()->update());  // the polled sink still gets the value
  EXPECT_EQ(polled.tracks()->published_at(), woken.tracks()->published_at());
}

TEST(OutputStream, SamplesOnlyForSinksThatAskAndCopiedWithoutBlocking) {
  SinkDepths d;
  d.samples = 2;
  d.max_laser_beams = 16;
  OutputStream out(d);
  EXPECT_FALSE(out.scans(Topic::kScanLow).wanted());
  SinkPort& s = out.add_sink("rec", topics({Topic::kScanLow}));
  EXPECT_TRUE(out.scans(Topic::kScanLow).wanted());
  EXPECT_FALSE(out.scans(Topic::kScanHigh).wanted());
  hal::LaserScan scan;
  scan.ranges_m.assign(16, 1.5f);
  for (int i = 0; i < 5; ++i) {
    scan.header.seq = static_cast<std::uint64_t>(i);
    out.scans(Topic::kScanLow).publish(scan);  // 2 fit, 3 dropped newest
  }
  EXPECT_TRUE(s.bell().wait(std::chrono::milliseconds(0)));
  SampleQueue<hal::LaserScan>* q = s.scans(Topic::kScanLow);
  ASSERT_NE(q, nullptr);
  hal::LaserScan* got = q->pop();
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->header.seq, 0u);
  EXPECT_EQ(got->ranges_m.size(), 16u);
  q->release();
  EXPECT_EQ(q->counters().dropped, 3u);
}

TEST(OutputStream, PublishersAndASinkOnTwoThreads) {
  OutputStream out;
  SinkPort& s = out.add_sink("s", topics({Topic::kEvents}));
  EventOut& a = out.event_source("a");
  EventOut& b = out.event_source("b");
  constexpr int kN = 2000;
  std::thread ta([&] {
    for (int i = 0; i < kN; ++i) a.publish(person(1));
  });
  std::thread tb([&] {
    for (int i = 0; i < kN; ++i) b.publish(person(2));
  });
  std::uint64_t got = 0, dropped = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end) {
    s.bell().wait(std::chrono::milliseconds(5));
    s.drain_events([&](const Event&) { ++got; });
    dropped = s.counters()[0].dropped;
    if (got + dropped == 2u * kN) break;
  }
  ta.join();
  tb.join();
  s.drain_events([&](const Event&) { ++got; });
  EXPECT_EQ(got + s.counters()[0].dropped, 2u * kN);
  EXPECT_EQ(out.events_published(), 2u * kN);
}

}  // namespace
}  // namespace att::daemon
