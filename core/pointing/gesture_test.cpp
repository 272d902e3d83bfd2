#include "core/pointing/gesture.hpp"

#include <gtest/gtest.h>

namespace att::core::pointing {
namespace {

ArmObservation obs(bool arm, double phi, double v) {
  ArmObservation o;
  o.features.valid = arm;
  o.features.r_m = 0.75;
  o.features.phi_rad = phi;
  o.features.v_m_s = v;
  o.head_m = Eigen::Vector3d(2, 0, 1.6);
  o.hand_m = Eigen::Vector3d(1.5, 0.4, 1.5);
  o.elbow_m = Eigen::Vector3d(1.7, 0.3, 1.4);
  return o;
}

int count_gestures(const std::vector<ArmObservation>& seq, const PhaseParams& pp) {
  GestureDetector det(pp, TargetParams{}, PhaseHmm::default_model());
  int n = 0;
  for (const auto& o : seq) n += det.update(o, {}) ? 1 : 0;
  return n;
}

// rest (no arm) - preparation - hold with a few frames that look like motion (the hold
// posterior dips) - retraction - rest: one gesture, not two (hold_gap_frames / rearm_frames).
TEST(GestureDetector, OneGesturePerHoldDespiteAPosteriorDip) {
  std::vector<ArmObservation> seq;
  for (int i = 0; i < 30; ++i) seq.push_back(obs(false, 0, 0));
  for (int i = 0; i < 15; ++i) seq.push_back(obs(true, 0.2 + 0.08 * i, 0.9));
  for (int i = 0; i < 30; ++i) seq.push_back(obs(true, 1.4, 0.04));
  for (int i = 0; i < 6; ++i) seq.push_back(obs(true, 0.9, 1.2));  // a jump of the hand estimate
  for (int i = 0; i < 30; ++i) seq.push_back(obs(true, 1.4, 0.04));
  for (int i = 0; i < 15; ++i) seq.push_back(obs(true, 1.4 - 0.08 * i, 0.9));
  for (int i = 0; i < 40; ++i) seq.push_back(obs(false, 0, 0));
  PhaseParams pp;
  EXPECT_EQ(count_gestures(seq, pp), 1);
  // The same sequence twice with a rest between: two gestures.
  std::vector<ArmObservation> two = seq;
  two.insert(two.end(), seq.begin(), seq.end());
  EXPECT_EQ(count_gestures(two, pp), 2);
}

}  // namespace
}  // namespace att::core::pointing
