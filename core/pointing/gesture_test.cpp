#include "core/pointing/gesture.hpp"

#include <gtest/gtest.h>

#include <random>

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

// A still hand at 3.5 m scatters by more than the 8 cm spread (depth noise ~ range^2):
// the spread allowed grows with the hand's range beyond hand_median_ref_range_m, so the
// hold is reported there, but the same scatter at 1.5 m (or with the growth off) is not.
TEST(GestureDetector, HoldSpreadGrowsWithTheHandsRange) {
  const Eigen::Vector3d still(1.5, 0.4, 1.5);
  auto scatter = [&](int i) { return Eigen::Vector3d(still + Eigen::Vector3d(0, (i % 2) ? 0.12 : -0.12, 0)); };
  auto at_range = [&](double range_m) {
    auto seq = gesture_with_hold(scatter);
    for (auto& o : seq) o.hand_range_m = o.features.valid ? range_m : 0.0;
    return seq;
  };
  PhaseParams pp;
  pp.hold_spread_with_range = true;
  const auto far = gestures(at_range(3.5), pp);
  ASSERT_EQ(far.size(), 1u);
  EXPECT_LT((far[0].hand_m - still).norm(), 0.01);  // the 4-frame mean of the scatter
  EXPECT_TRUE(gestures(at_range(1.5), pp).empty());
  EXPECT_TRUE(gestures(at_range(0.0), pp).empty());  // range unknown: the fixed spread
  pp.hold_spread_with_range = false;
  EXPECT_TRUE(gestures(at_range(3.5), pp).empty());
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


// Issue 15, cause (a): beyond ~2.5 m the hand estimate of a still arm jitters by a few cm
// and jumps to another end of the arm segment every few frames. The raw speed then looks
// like motion and the HMM never decodes the hold; the median hand does not move.
// `hand(i)` of a still hand at 3.5 m: 1.5 cm noise per axis, every 5th frame 0.5 m off.
std::vector<Eigen::Vector3d> jittery_still_hand(int n) {
  std::mt19937 rng(15);
  std::normal_distribution<double> noise(0.0, 0.015);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d h(3.0, 0.4, 1.45);
    h += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i % 5 == 2) h += Eigen::Vector3d(0.1, -0.45, -0.2);  // the other end of the segment
    out.push_back(h);
  }
  return out;
}

TEST(HandFilter, StillHandWithJumpsIsStill) {
  const auto hands = jittery_still_hand(60);
  auto speeds = [&](int median_frames) {
    HandFilter f(median_frames, 3);
    std::vector<double> v;
    for (std::size_t i = 0; i < hands.size(); ++i) {
      f.add(hands[i], static_cast<double>(i) / 30.0);
      if (i >= 10) v.push_back(f.speed_m_s());
    }
    std::sort(v.begin(), v.end());
    return v;
  };
  // The pipeline's window for a hand 3.5 m from the camera (PhaseParams defaults).
  const PhaseParams def;
  const int window = HandFilter::window_for_range(def.hand_median_frames, def.hand_median_ref_range_m, 3.5);
  const auto raw = speeds(1), filtered = speeds(window);
  // Raw (the paper's hand): most frames look like a moving hand (the trained still hold
  // is ~0.07 m/s, the preparation 0.5-3 m/s).
  EXPECT_GT(raw[raw.size() / 2], 0.5);
  // Median hand: still in every frame.
  EXPECT_LT(filtered.back(), 0.35);
  EXPECT_LT(filtered[filtered.size() / 2], 0.2);
  // The filtered hand is the still hand, not pulled towards the jumps.
  HandFilter f(window, 3);
  for (std::size_t i = 0; i < hands.size(); ++i) f.add(hands[i], static_cast<double>(i) / 30.0);
  EXPECT_LT((f.hand() - Eigen::Vector3d(3.0, 0.4, 1.45)).norm(), 0.04);
  f.reset();
  EXPECT_EQ(f.frames(), 0);
  EXPECT_DOUBLE_EQ(f.speed_m_s(), 0.0);
  // The window grows with the depth noise (range^2) beyond the reference range.
  EXPECT_EQ(HandFilter::window_for_range(3, 2.2, 1.5), 3);
  EXPECT_EQ(HandFilter::window_for_range(3, 2.2, 3.5), 9);
  EXPECT_EQ(HandFilter::window_for_range(3, 2.2, 6.0), HandFilter::kMaxFrames);
  EXPECT_EQ(HandFilter::window_for_range(1, 2.2, 3.5), 1);
  EXPECT_EQ(HandFilter::window_for_range(3, 0.0, 3.5), 3);
}

// The same hold through the detector, features as the pipeline makes them: with the
// filter a gesture, with the raw hand (hand_median_frames 1, before issue 15) none.
TEST(HandFilter, HoldWithAJitteryHandGivesAGesture) {
  auto run = [](int median_frames) {
    PhaseParams pp;
    pp.hand_median_frames = median_frames;
    HandFilter filt(HandFilter::window_for_range(pp.hand_median_frames, pp.hand_median_ref_range_m, 3.5),
                    pp.velocity_window_frames);
    std::vector<ArmObservation> seq;
    double t = 0;
    auto push = [&](bool arm, const Eigen::Vector3d& hand, double phi) {
      ArmObservation o = obs(arm, phi, 0);
      o.stamp = hal::time_from_seconds(t);
      if (arm) {
        o.hand_m = hand;
        filt.add(hand, t);
        o.features.v_m_s = filt.speed_m_s();
        o.features.r_m = (filt.hand() - o.head_m).norm();
      } else {
        filt.reset();
      }
      seq.push_back(o);
      t += 1.0 / 30;
    };
    const Eigen::Vector3d rest(3.05, 0.25, 0.9), held(3.0, 0.4, 1.45);
    for (int i = 0; i < 30; ++i) push(false, rest, 0);
    for (int i = 0; i < 15; ++i) push(true, rest + (held - rest) * (i / 15.0), 0.2 + 0.08 * i);
    const auto hands = jittery_still_hand(45);
    for (const auto& h : hands) push(true, h, 1.4);
    for (int i = 0; i < 15; ++i) push(true, held + (rest - held) * (i / 15.0), 1.4 - 0.08 * i);
    for (int i = 0; i < 40; ++i) push(false, rest, 0);
    return gestures(seq, pp);
  };
  const auto with = run(PhaseParams{}.hand_median_frames);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_LT((with[0].hand_m - Eigen::Vector3d(3.0, 0.4, 1.45)).norm(), 0.05);
  EXPECT_TRUE(run(1).empty());
}

}  // namespace
}  // namespace att::core::pointing
