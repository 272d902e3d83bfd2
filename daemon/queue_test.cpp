#include "daemon/queue.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "hal/types.hpp"

using namespace att::daemon;
using att::hal::LaserScan;

namespace {
void init_scan(LaserScan& s) { s.ranges_m.reserve(1081); }
}  // namespace

TEST(SampleQueue, KeepsOrderAndDropsNewestWhenFull) {
  SampleQueue<LaserScan> q("q", 3, OverflowPolicy::kDropNewest, init_scan);
  for (int i = 0; i < 5; ++i) {
    q.acquire().header.seq = static_cast<std::uint64_t>(i);
    q.publish();
  }
  const auto c = q.counters();
  EXPECT_EQ(c.pushed, 3u);
  EXPECT_EQ(c.dropped, 2u);
  for (std::uint64_t i = 0; i < 3; ++i) {
    LaserScan* s = q.pop();
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->header.seq, i);  // oldest kept, newest dropped
    q.release();
  }
  EXPECT_EQ(q.pop(), nullptr);
}

TEST(SampleQueue, SkipToLatestHandsOutNewestAndCountsSkipped) {
  SampleQueue<LaserScan> q("q", 4, OverflowPolicy::kSkipToLatest, init_scan);
  for (int i = 0; i < 3; ++i) {
    q.acquire().header.seq = static_cast<std::uint64_t>(10 + i);
    q.publish();
  }
  LaserScan* s = q.pop();
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->header.seq, 12u);
  EXPECT_EQ(q.counters().skipped, 2u);
  q.release();
  // the skipped slots went back to the pool: four more fit
  for (int i = 0; i < 4; ++i) {
    q.acquire();
    EXPECT_TRUE(q.publish());
  }
  EXPECT_EQ(q.counters().dropped, 0u);
}

TEST(SampleQueue, SlotsKeepTheirReservedCapacity) {
  SampleQueue<LaserScan> q("q", 2, OverflowPolicy::kDropNewest, init_scan);
  for (int round = 0; round < 10; ++round) {
    LaserScan& s = q.acquire();
    EXPECT_GE(s.ranges_m.capacity(), 1081u);
    const float* before = s.ranges_m.data();
    s.ranges_m.resize(1081);
    EXPECT_EQ(before, s.ranges_m.data());  // no reallocation on the running path
    q.publish();
    ASSERT_NE(q.pop(), nullptr);
    q.release();
  }
}

TEST(SampleQueue, PublishWithoutAcquireIsNoop) {
  SampleQueue<LaserScan> q("q", 1, OverflowPolicy::kDropNewest);
  EXPECT_FALSE(q.publish());
  EXPECT_EQ(q.counters().pushed, 0u);
}

TEST(SampleQueue, ConcurrentProducerConsumerLosesNothingUnaccounted) {
  SampleQueue<LaserScan> q("q", 8, OverflowPolicy::kDropNewest, init_scan);
  constexpr std::uint64_t kN = 20000;
  std::atomic<bool> done{false};
  std::uint64_t received = 0, last = 0;
  bool ordered = true;
  std::thread consumer([&] {
    for (;;) {
      if (LaserScan* s = q.pop()) {
        if (received > 0 && s->header.seq <= last) ordered = false;
        last = s->header.seq;
        if (s->ranges_m.size() != 16 || s->ranges_m[15] != static_cast<float>(s->header.seq)) ordered = false;
        ++received;
        q.release();
      } else if (done.load()) {
        if (!q.pop()) break;
        q.release();
        ++received;
      }
    }
  });
  for (std::uint64_t i = 0; i < kN; ++i) {
    LaserScan& s = q.acquire();
    s.header.seq = i;
    s.ranges_m.assign(16, static_cast<float>(i));
    q.publish();
  }
  done = true;
  consumer.join();
  const auto c = q.counters();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(c.pushed + c.dropped, kN);
  EXPECT_EQ(received, c.pushed);
}

TEST(Doorbell, WakesAndTimesOut) {
  Doorbell b;
  EXPECT_FALSE(b.wait(std::chrono::milliseconds(1)));
  b.ring();
  b.ring();
  EXPECT_TRUE(b.wait(std::chrono::milliseconds(100)));
  EXPECT_FALSE(b.wait(std::chrono::milliseconds(1)));  // both rings consumed at once
}

TEST(LatestBox, ReaderSeesLatestOnly) {
  LatestBox<int> box(0);
  EXPECT_FALSE(box.update());
  box.write(1);
  box.write(2);
  EXPECT_TRUE(box.update());
  EXPECT_EQ(box.read(), 2);
  EXPECT_FALSE(box.update());
  EXPECT_EQ(box.read(), 2);
  EXPECT_EQ(box.writes(), 2u);
}

TEST(LatestBox, ConcurrentWriterNeverTearsAValue) {
  struct Pair {
    std::uint64_t a = 0, b = 0;
    std::vector<int> v;
  };
  Pair init;
  init.v.reserve(8);
  LatestBox<Pair> box(init);
  std::atomic<bool> done{false};
  bool torn = false, monotonic = true;
  std::thread reader([&] {
    std::uint64_t last = 0;
    while (!done.load()) {
      if (box.update()) {
        const Pair& p = box.read();
        if (p.a != p.b || p.v.size() != 3 || p.v[2] != static_cast<int>(p.a % 1000)) torn = true;
        if (p.a < last) monotonic = false;
        last = p.a;
      }
    }
  });
  for (std::uint64_t i = 1; i <= 50000; ++i) {
    Pair& w = box.write_buffer();
    w.a = i;
    w.v.assign(3, static_cast<int>(i % 1000));
    w.b = i;
    box.publish();
  }
  done = true;
  reader.join();
  EXPECT_FALSE(torn);
  EXPECT_TRUE(monotonic);
}

TEST(EventRing, DropsNewestWhenFull) {
  EventRing<int> r(2);
  EXPECT_TRUE(r.push(1));
  EXPECT_TRUE(r.push(2));
  EXPECT_FALSE(r.push(3));
  EXPECT_EQ(r.counters().dropped, 1u);
  int v = 0;
  ASSERT_TRUE(r.pop(v));
  EXPECT_EQ(v, 1);
}

TEST(Mailbox, TakeGetsThePostedValueOnce) {
  Mailbox<std::vector<int>> m;
  std::vector<int> out;
  EXPECT_FALSE(m.take(out));
  m.post({1, 2});
  m.post({3});
  ASSERT_TRUE(m.take(out));
  EXPECT_EQ(out, std::vector<int>{3});
  EXPECT_FALSE(m.take(out));
}

TEST(Mailbox, ConcurrentPostAndTake) {
  Mailbox<std::vector<int>> m;
  std::atomic<bool> done{false};
  int last = -1;
  bool ok = true;
  std::thread t([&] {
    std::vector<int> v;
    while (!done.load()) {
      if (m.take(v)) {
        if (v.size() != 2 || v[0] != v[1] || v[0] < last) ok = false;
        last = v[0];
      }
    }
  });
  for (int i = 0; i < 20000; ++i) m.post({i, i});
  done = true;
  t.join();
  EXPECT_TRUE(ok);
}
