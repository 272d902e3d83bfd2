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
  std::remove(path.c_str());
  EXPECT_THROW(PhaseHmm::load("/nonexistent/model.yaml"), std::runtime_error);
}

}  // namespace
}  // namespace att::core::pointing
