#include "drivers/sim/lockstep.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace att::sim {
namespace {

Scenario scenario() {
  const auto dir = std::filesystem::temp_directory_path() / "att_sim_lockstep_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / "l.yaml";
  std::ofstream(p) << "name: l\nseed: 9\nduration_s: 1\npeople:\n  - start_m: [3, 0]\n    script:\n"
                      "      - walk: {to_m: [[1.5, 0]]}\n";
  return load_scenario(p.string());
}

struct Recorder : LockstepVisitor {
  std::vector<std::pair<double, int>> events;  // (t, kind)
  std::vector<float> low_ranges;
  std::vector<std::array<double, 3>> tof_head;
  Lockstep* ls = nullptr;
  void on_laser(int which, const hal::LaserScan& s) override {
    events.push_back({hal::to_seconds(s.header.stamp), which});
    if (which == 0) low_ranges.insert(low_ranges.end(), s.ranges_m.begin(), s.ranges_m.end());
  }
  void on_tof(const hal::TofFrame& f) override {
    events.push_back({hal::to_seconds(f.header.stamp), 2});
    tof_head.push_back(ls->head().positions());
  }
  void on_colour(const hal::ColourImage& c) override { events.push_back({hal::to_seconds(c.header.stamp), 3}); }
  void on_odometry(const hal::Odometry& o) override { events.push_back({hal::to_seconds(o.header.stamp), 4}); }
  void on_joints(const hal::JointStates& j) override {
    events.push_back({hal::to_seconds(j.header.stamp), 5});
    if (j.header.seq == 10) {
      hal::JointCommand c;
      c.target_rad = {0, 0.5, 0};
      ls->head().command(c);
    }
  }
};

TEST(SimLockstep, EventsInTimeOrderAtTheSensorRates) {
  const World w(scenario(), hal::RobotGeometry{}, SensorProfiles{});
  LockstepOptions o;
  o.colour = false;  // keep the test fast
  Lockstep ls(w, o);
  Recorder r;
  r.ls = &ls;
  ls.run(r);
  int counts[6] = {};
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    counts[r.events[i].second]++;
    if (i) {
      EXPECT_GE(r.events[i].first, r.events[i - 1].first);
    }
  }
  EXPECT_EQ(counts[0], 41);  // 0..1 s at 40 Hz, both ends
  EXPECT_EQ(counts[1], 40);  // phase 12.5 ms
  EXPECT_EQ(counts[2], 30);
  EXPECT_EQ(counts[3], 0);
  EXPECT_EQ(counts[4], 51);
  // The head moved after the command and images saw it.
  EXPECT_EQ(r.tof_head.front()[1], 0.0);
  EXPECT_GT(r.tof_head.back()[1], 0.4);
}

TEST(SimLockstep, Deterministic) {
  const World w(scenario(), hal::RobotGeometry{}, SensorProfiles{});
  LockstepOptions o;
  o.tof = o.colour = false;
  Recorder a, b;
  Lockstep la(w, o), lb(w, o);
  a.ls = &la;
  b.ls = &lb;
  la.run(a);
  lb.run(b);
  ASSERT_EQ(a.low_ranges.size(), b.low_ranges.size());
  EXPECT_EQ(0, std::memcmp(a.low_ranges.data(), b.low_ranges.data(), a.low_ranges.size() * sizeof(float)));
}

TEST(SimLockstep, VisitorCanStopAndResume) {
  const World w(scenario(), hal::RobotGeometry{}, SensorProfiles{});
  struct Stopper : LockstepVisitor {
    bool keep_running(hal::Time t) override { return hal::to_seconds(t) < 0.5; }
  } s;
  LockstepOptions o;
  o.tof = o.colour = false;
  Lockstep ls(w, o);
  ls.run(s);
  EXPECT_LT(ls.now_s(), 0.5);
  LockstepVisitor all;
  ls.run(all);
  EXPECT_NEAR(ls.now_s(), 1.0, 1e-9);
}

}  // namespace
}  // namespace att::sim
