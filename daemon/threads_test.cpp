#include "daemon/threads.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <set>

using namespace att::daemon;

TEST(ThreadTable, NamesAreUniqueFitTheKernelAndMatchTheConfig) {
  std::set<std::string_view> names;
  for (const auto& s : kThreadTable) {
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
    EXPECT_LE(s.name.size(), 15u) << s.name;
    if (s.policy == SchedPolicy::kFifo) {
      EXPECT_GE(s.priority, 1);
      EXPECT_LE(s.priority, 99);
    }
  }
  for (const auto& n : att::config::daemon_thread_names()) EXPECT_NO_THROW(thread_spec(n)) << n;
  EXPECT_EQ(att::config::daemon_thread_names().size(), std::size(kThreadTable));
  EXPECT_THROW(thread_spec("nope"), std::out_of_range);
}

TEST(TableThread, NamesTheThreadAndRunsTheBody) {
  std::string seen;
  {
    TableThread t(thread_spec("tracker"), att::config::RealtimeMode::kOff, nullptr, [&](LoopStats& s) {
      char buf[16] = {};
      pthread_getname_np(pthread_self(), buf, sizeof buf);
      seen = buf;
      s.loop_done(std::chrono::microseconds(5));
    }, nullptr);
    t.join();
    EXPECT_EQ(t.stats().loops.load(), 1u);
  }
  EXPECT_EQ(seen, "tracker");
}

TEST(TableThread, WarnModeFallsBackWithAWarning) {
  // Unprivileged test runs cannot get SCHED_FIFO; as root they can. Either way the
  // thread runs, and the warning exists exactly when real-time was refused.
  std::string warning;
  bool rt = false;
  TableThread t(thread_spec("laser_low"), att::config::RealtimeMode::kWarn, nullptr,
                [&](LoopStats& s) { rt = s.realtime.load(); }, [&](const std::string& w) { warning = w; });
  t.join();
  EXPECT_EQ(rt, warning.empty());
}

TEST(TableThread, OverrideChangesPriorityAndCpu) {
  att::config::ThreadOverride ov;
  ov.priority = 42;
  ov.cpu = 0;
  TableThread t(thread_spec("gaze"), att::config::RealtimeMode::kOff, &ov, [](LoopStats&) {}, nullptr);
  t.join();
  EXPECT_EQ(t.spec().priority, 42);
  EXPECT_EQ(t.spec().cpu, 0);
}

TEST(PeriodicTimer, CountsOverruns) {
  LoopStats s;
  PeriodicTimer timer(std::chrono::milliseconds(2));
  EXPECT_TRUE(timer.wait(s));
  std::this_thread::sleep_for(std::chrono::milliseconds(10));  // the loop body "overran"
  EXPECT_FALSE(timer.wait(s));
  EXPECT_EQ(s.overruns.load(), 1u);
}
