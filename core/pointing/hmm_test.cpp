#include "core/pointing/hmm.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace att::core::pointing {
namespace {

// A synthetic gesture: rest, preparation (arm rising, fast), hold (raised, still),
// retraction, rest. Features with noise.
LabelledSequence synth_gesture(std::mt19937& rng, int rest0, int prep, int hold, int retr, int rest1) {
  std::normal_distribution<double> n(0, 1);
  LabelledSequence s;
  auto push = [&](Phase ph, double r, double phi, double v) {
    Features f;
    f.valid = true;
    f.r_m = r + 0.02 * n(rng);
    f.phi_rad = phi + 0.05 * n(rng);
    f.v_m_s = std::abs(v + 0.05 * n(rng));
    s.features.push_back(f);
    s.labels.push_back(ph);
  };
  for (int i = 0; i < rest0; ++i) push(Phase::kRest, 0.8, 0.15, 0.03);
  for (int i = 0; i < prep; ++i) {
    const double a = (i + 0.5) / prep;
    push(Phase::kPreparation, 0.8 - 0.2 * std::sin(a * M_PI), 0.15 + 1.3 * a, 1.2 * std::sin(a * M_PI));
  }
  for (int i = 0; i < hold; ++i) push(Phase::kHold, 0.78, 1.45, 0.04);
  for (int i = 0; i < retr; ++i) {
    const double a = (i + 0.5) / retr;
    push(Phase::kRetraction, 0.8 - 0.2 * std::sin(a * M_PI), 1.45 - 1.3 * a, 1.0 * std::sin(a * M_PI));
  }
  for (int i = 0; i < rest1; ++i) push(Phase::kRest, 0.8, 0.15, 0.03);
  return s;
}

int first_hold(PhaseHmm& h, const LabelledSequence& s) {
  h.reset();
  for (std::size_t t = 0; t < s.features.size(); ++t)
    if (h.step(s.features[t]) == Phase::kHold) return static_cast<int>(t);
  return -1;
}

TEST(PhaseHmm, DefaultModelFindsHoldPhaseOnline) {
  std::mt19937 rng(3);
  const auto s = synth_gesture(rng, 30, 20, 30, 20, 30);
  PhaseHmm h = PhaseHmm::default_model();
  const int t = first_hold(h, s);
  ASSERT_GE(t, 0);
  EXPECT_GE(t, 45);  // not before the preparation ends (50) minus a few frames
  EXPECT_LE(t, 60);
}

TEST(PhaseHmm, TrainedModelDecodesPhases) {
  std::mt19937 rng(5);
  std::vector<LabelledSequence> train;
  for (int k = 0; k < 12; ++k) train.push_back(synth_gesture(rng, 20 + k, 15 + k % 5, 20 + 2 * k, 15 + k % 4, 20));
  PhaseHmm h;
  h.train(train);
  const auto test = synth_gesture(rng, 25, 18, 35, 17, 25);
  const int t = first_hold(h, test);
  ASSERT_GE(t, 0);
  EXPECT_NEAR(t, 25 + 18, 6);
  // Offline Viterbi labels most frames right.
  const auto vit = h.viterbi(test.features);
  int ok = 0;
  for (std::size_t i = 0; i < vit.size(); ++i) ok += vit[i] == test.labels[i];
  EXPECT_GT(ok, static_cast<int>(0.85 * vit.size()));
  // A rest-only sequence never enters hold.
  LabelledSequence rest = synth_gesture(rng, 120, 0, 0, 0, 0);
  EXPECT_EQ(first_hold(h, rest), -1);
}

TEST(PhaseHmm, InvalidFramesCountAsRest) {
  PhaseHmm h = PhaseHmm::default_model();
  Features none;
  for (int i = 0; i < 50; ++i) EXPECT_EQ(h.step(none), Phase::kRest);
}

TEST(PhaseHmm, SaveLoadRoundTrip) {
  std::mt19937 rng(9);
  std::vector<LabelledSequence> train;
  for (int k = 0; k < 4; ++k) train.push_back(synth_gesture(rng, 20, 15, 25, 15, 20));
  PhaseHmm h;
  h.train(train);
  const std::string path = ::testing::TempDir() + "/pointing_hmm_test.yaml";
  h.save(path, "test");
  const PhaseHmm g = PhaseHmm::load(path);
  EXPECT_EQ(g.state_count(), h.state_count());
  EXPECT_TRUE(g.means().isApprox(h.means(), 1e-9));
  EXPECT_TRUE(g.transitions().isApprox(h.transitions(), 1e-9));
  EXPECT_TRUE(g.no_arm_probability().isApprox(h.no_arm_probability(), 1e-9));
  std::remove(path.c_str());
  EXPECT_THROW(PhaseHmm::load("/nonexistent/model.yaml"), std::runtime_error);
}

// At rest mostly no arm is segmented, in the hold nearly always one: the trained
// per-state "no arm" probability follows the data, and a still, low-held arm (pointing
// at the floor) still decodes as hold because the speed enters as log(v + v0).
TEST(PhaseHmm, LearnsNoArmProbabilityAndKeepsLowStillArmInHold) {
  std::mt19937 rng(5);
  std::vector<LabelledSequence> train;
  for (int k = 0; k < 6; ++k) {
    LabelledSequence s = synth_gesture(rng, 30, 15, 30, 15, 30);
    for (std::size_t t = 0; t < s.labels.size(); ++t)
      if (s.labels[t] == Phase::kRest && t % 10 != 0) s.features[t].valid = false;  // 90 % no arm at rest
    // Half the gestures point low (phi ~ 30 deg, like the floor beside the person).
    if (k % 2)
      for (std::size_t t = 0; t < s.labels.size(); ++t)
        if (s.labels[t] == Phase::kHold) s.features[t].phi_rad = 0.5;
    train.push_back(s);
  }
  PhaseHmm h;
  h.train(train);
  EXPECT_GT(h.no_arm_probability()(0), 0.8);
  for (int st = 0; st < h.state_count(); ++st)
    if (h.phase_of_state(st) == Phase::kHold) {
      EXPECT_LT(h.no_arm_probability()(st), 0.05);
    }
  LabelledSequence test = synth_gesture(rng, 30, 15, 30, 15, 30);
  for (std::size_t t = 0; t < test.labels.size(); ++t) {
    if (test.labels[t] == Phase::kRest) test.features[t].valid = false;
    if (test.labels[t] == Phase::kHold) test.features[t].phi_rad = 0.5;
  }
  const int fh = first_hold(h, test);
  EXPECT_GE(fh, 30 + 10);
  EXPECT_LE(fh, 30 + 15 + 8);
}

// Model files of format 1 (speed in m/s, no "no arm" probabilities) still load.
TEST(PhaseHmm, LoadsFormat1Models) {
  const std::string path = ::testing::TempDir() + "/pointing_hmm_v1.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("%YAML:1.0\n---\nformat: attentiond-pointing-hmm-1\nstates_per_phase: [ 1, 1, 1, 1 ]\n"
               "transitions: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n"
               "   data: [ 0.9, 0.1, 0., 0., 0., 0.9, 0.1, 0., 0., 0., 0.9, 0.1, 0.1, 0., 0., 0.9 ]\n"
               "means: !!opencv-matrix\n   rows: 4\n   cols: 3\n   dt: d\n"
               "   data: [ 0.8, 0.2, 0.05, 0.7, 0.8, 0.8, 0.8, 1.4, 0.05, 0.7, 0.8, 0.8 ]\n"
               "variances: !!opencv-matrix\n   rows: 4\n   cols: 3\n   dt: d\n"
               "   data: [ 0.02, 0.06, 0.01, 0.04, 0.25, 0.2, 0.02, 0.2, 0.01, 0.04, 0.25, 0.2 ]\n",
               f);
    std::fclose(f);
  }
  PhaseHmm h = PhaseHmm::load(path);
  std::remove(path.c_str());
  EXPECT_EQ(h.state_count(), 4);
  EXPECT_DOUBLE_EQ(h.no_arm_probability()(0), 1.0);
  Features still;
  still.valid = true;
  still.r_m = 0.8;
  still.phi_rad = 1.4;
  still.v_m_s = 0.05;
  Features none;
  h.reset();
  for (int i = 0; i < 5; ++i) h.step(none);
  for (int i = 0; i < 40; ++i) h.step(still);
  EXPECT_GT(h.phase_posterior()[static_cast<std::size_t>(Phase::kHold)], 0.5);  // v read in m/s
}

}  // namespace
}  // namespace att::core::pointing
