#include "core/tracking/clear_mot.hpp"

#include <gtest/gtest.h>

using namespace att::core::tracking;

namespace {
MotObject o(std::int64_t id, double x, double y) { return {id, Eigen::Vector2d(x, y)}; }
}  // namespace

TEST(ClearMot, PerfectTrackingIsOne) {
  ClearMot m;
  for (int k = 0; k < 10; ++k) m.add_frame({o(1, k * 0.1, 0), o(2, 3, 1)}, {o(7, k * 0.1 + 0.1, 0), o(8, 3, 1)});
  const auto r = m.result();
  EXPECT_EQ(r.frames, 10);
  EXPECT_EQ(r.ground_truth, 20);
  EXPECT_EQ(r.matches, 20);
  EXPECT_EQ(r.misses, 0);
  EXPECT_EQ(r.false_positives, 0);
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_DOUBLE_EQ(r.mota, 1.0);
  EXPECT_NEAR(r.motp_m, 0.05, 1e-12);
}

TEST(ClearMot, MissesAndFalsePositivesBeyondThreshold) {
  ClearMot m(0.75);
  m.add_frame({o(1, 0, 0)}, {o(5, 0.8, 0)});  // too far: 1 miss + 1 fp
  m.add_frame({o(1, 0, 0)}, {});                // miss
  m.add_frame({}, {o(5, 0, 0)});                // fp
  const auto r = m.result();
  EXPECT_EQ(r.misses, 2);
  EXPECT_EQ(r.false_positives, 2);
  EXPECT_EQ(r.matches, 0);
  EXPECT_DOUBLE_EQ(r.mota, 1.0 - 4.0 / 2.0);
  EXPECT_DOUBLE_EQ(r.motp_m, 0.0);
}

TEST(ClearMot, IdentitySwitchCountedOnce) {
  ClearMot m;
  m.add_frame({o(1, 0, 0)}, {o(10, 0, 0)});
  m.add_frame({o(1, 0, 0)}, {o(11, 0, 0)});  // new hypothesis on the same person: switch
  m.add_frame({o(1, 0, 0)}, {o(11, 0, 0)});
  const auto r = m.result();
  EXPECT_EQ(r.id_switches, 1);
  EXPECT_EQ(r.matches, 3);
  EXPECT_NEAR(r.mota, 1.0 - 1.0 / 3.0, 1e-12);
}

TEST(ClearMot, SwitchAfterGapStillCounts) {
  ClearMot m;
  m.add_frame({o(1, 0, 0)}, {o(10, 0, 0)});
  m.add_frame({o(1, 0, 0)}, {});               // lost
  m.add_frame({o(1, 0, 0)}, {o(12, 0.1, 0)});  // re-acquired under a new id: mismatch
  EXPECT_EQ(m.result().id_switches, 1);
  EXPECT_EQ(m.result().misses, 1);
}

TEST(ClearMot, KeepsExistingCorrespondenceOverCloserNewcomer) {
  ClearMot m;
  m.add_frame({o(1, 0, 0)}, {o(10, 0.5, 0)});
  // hypothesis 11 is closer now, but 10 is still within 0.75 m: keep 10, 11 is a fp
  m.add_frame({o(1, 0, 0)}, {o(10, 0.5, 0), o(11, 0.05, 0)});
  const auto r = m.result();
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_EQ(r.false_positives, 1);
  EXPECT_NEAR(r.motp_m, 0.5, 1e-12);
}

TEST(ClearMot, OptimalAssignmentOfCrossingPeople) {
  ClearMot m;
  // greedy nearest-first would pair gt1-h20 (0.1) and leave gt2 unmatched (0.8 > 0.75)
  m.add_frame({o(1, 0, 0), o(2, 0.7, 0)}, {o(20, 0.1, 0), o(21, -0.5, 0)});
  const auto r = m.result();
  EXPECT_EQ(r.matches, 2);
  EXPECT_EQ(r.misses, 0);
}
