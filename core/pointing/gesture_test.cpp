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

// rest - preparation - hold - retraction - rest, with `hold_hand(i)` the hand of hold frame i.
template <class F>
std::vector<ArmObservation> gesture_with_hold(F hold_hand, int hold_frames = 30) {
  std::vector<ArmObservation> seq;
  for (int i = 0; i < 30; ++i) seq.push_back(obs(false, 0, 0));
  for (int i = 0; i < 15; ++i) seq.push_back(obs(true, 0.2 + 0.08 * i, 0.9));
  for (int i = 0; i < hold_frames; ++i) {
    ArmObservation o = obs(true, 1.4, 0.04);
    o.hand_m = hold_hand(i);
    seq.push_back(o);
  }
  for (int i = 0; i < 15; ++i) seq.push_back(obs(true, 1.4 - 0.08 * i, 0.9));
  for (int i = 0; i < 40; ++i) seq.push_back(obs(false, 0, 0));
  return seq;
}

std::vector<PointingGesture> gestures(const std::vector<ArmObservation>& seq, const PhaseParams& pp) {
  GestureDetector det(pp, TargetParams{}, PhaseHmm::default_model());
  std::vector<PointingGesture> out;
  for (const auto& o : seq)
    if (auto g = det.update(o, {})) out.push_back(*g);
  return out;
}

// The hold posterior rises while the hand estimate still jumps between arm pieces (the
// first hold frames); the ray must come from the frames after the hand has come to rest.
TEST(GestureDetector, RaysFromTheHandAtRestNotFromTheArrivingArm) {
  const Eigen::Vector3d still(1.5, 0.4, 1.5);
  auto hand = [&](int i) {
    if (i < 8) return Eigen::Vector3d(1.8 - 0.03 * i, (i % 2) ? 0.1 : 0.6, 1.1 + 0.05 * i);  // arriving, jumping
    return Eigen::Vector3d(still + Eigen::Vector3d(0.005 * (i % 3), -0.004 * (i % 2), 0.003 * (i % 4)));
  };
  const auto seq = gesture_with_hold(hand);
  PhaseParams pp;
  auto g = gestures(seq, pp);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_LT((g[0].hand_m - still).norm(), 0.02);
  // The paper's behaviour (report at the min_hold_frames-th hold frame, averaged from the
  // start of the run) averages the arriving arm.
  pp.hold_max_hand_spread_m = 0;
  g = gestures(seq, pp);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_GT((g[0].hand_m - still).norm(), 0.10);
}

// A hold whose hand never comes to rest gives no gesture (no ray rather than a wrong one).
TEST(GestureDetector, NoGestureWhenTheHandNeverComesToRest) {
  auto hand = [](int i) { return Eigen::Vector3d(1.5, (i % 2) ? 0.2 : 0.5, 1.5); };
  const auto seq = gesture_with_hold(hand);
  PhaseParams pp;
  EXPECT_TRUE(gestures(seq, pp).empty());
  pp.hold_max_hand_spread_m = 0;
  EXPECT_EQ(gestures(seq, pp).size(), 1u);
}

// Frames whose hand is a cut (no free end of the arm) or clipped by the image border do
// not enter the rays when their rejection is on; the HMM still sees them.
TEST(GestureDetector, CutOrClippedHandsDoNotEnterTheRays) {
  const Eigen::Vector3d good(1.5, 0.4, 1.5), cut(1.9, 0.1, 1.2);
  auto seq = gesture_with_hold([&](int i) { return i < 20 ? cut : good; });
  for (std::size_t k = 0; k < seq.size(); ++k)
    if ((seq[k].hand_m - cut).norm() < 1e-9) seq[k].hand_cut = true;
  PhaseParams pp;
  auto g = gestures(seq, pp);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_LT((g[0].hand_m - good).norm(), 1e-6);
  pp.reject_cut_hand = false;
  g = gestures(seq, pp);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_LT((g[0].hand_m - cut).norm(), 1e-6);
  // All hold frames cut: no gesture.
  auto all_cut = gesture_with_hold([&](int) { return cut; });
  for (auto& o : all_cut) o.hand_cut = o.features.valid;
  EXPECT_TRUE(gestures(all_cut, PhaseParams{}).empty());
  // Clipped at the image border: counted by default, rejected on request.
  auto clipped = gesture_with_hold([&](int) { return good; });
  for (auto& o : clipped) o.hand_at_border = o.features.valid;
  PhaseParams pb;
  EXPECT_EQ(gestures(clipped, pb).size(), 1u);
  pb.reject_hand_at_border = true;
  EXPECT_TRUE(gestures(clipped, pb).empty());
}

}  // namespace
}  // namespace att::core::pointing
