#pragma once
// Gesture-phase HMM (paper V-4): left-to-right HMMs for preparation, hold and
// retraction, composed in that order with a rest state before and after (topology of
// the paper's ref. [15]):
//
//   rest -> prep_1 -> .. -> prep_n -> hold_1 -> .. -> hold_m -> retr_1 -> .. -> retr_k -> rest
//
// every state with a self loop. Emissions: one diagonal Gaussian per state over the
// feature vector f = (r_m, phi_rad, log(v_m_s + kSpeedOffset)). Training is supervised
// from per-frame phase labels (the simulator's GesturePhase): each labelled phase segment
// is split evenly over
// its states, then refined by Viterbi re-estimation constrained to the labels
// (segmental k-means). A frame without an arm is an observation too: each state has a
// trained probability of "no arm" (the arm is not always segmented, and at rest there
// is mostly none). Decoding is online (forward algorithm, one step per frame).
// Not thread-safe; no allocation in step() after construction.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/pointing/types.hpp"

namespace att::core::pointing {

/// One labelled feature sequence (one person's frames at the camera rate).
struct LabelledSequence {
  std::vector<Features> features;
  std::vector<Phase> labels;
};

class PhaseHmm {
 public:
  static constexpr int kDim = 3;
  /// The speed enters the Gaussians as log(v + kSpeedOffset) (m/s): hand speeds are
  /// positive and skewed (still ~0.07 m/s, moving 0.2-3 m/s), a Gaussian over v itself
  /// gave the moving phases so wide a speed variance that a still arm held low (pointing
  /// at the floor beside the person) was decoded as preparation. 0.05 m/s ~ the speed
  /// noise of a still hand. Model files of format 1 (v in m/s) still load.
  static constexpr double kSpeedOffset = 0.05;
  /// Default topology: 1 rest, 3 preparation, 3 hold, 3 retraction states (3 hold states
  /// since 14 Dec 2026: arrival, still hold, departure; chosen on the training persons of
  /// VI-B, docs/eval/pointing.md); untrained (hand-set emissions good enough for tests,
  /// see default_model()).
  PhaseHmm();
  explicit PhaseHmm(const std::array<int, kPhaseCount>& states_per_phase);

  /// A hand-made model (rest: arm down, slow; prep/retraction: arm moving; hold: arm
  /// raised, still). Used when no model file is given.
  static PhaseHmm default_model();

  /// Supervised training (see file comment). Throws std::invalid_argument without data.
  void train(const std::vector<LabelledSequence>& data, int refine_iterations = 3);

  /// Load / save the model file (YAML via cv::FileStorage). Throws std::runtime_error
  /// with the path on failure.
  static PhaseHmm load(const std::string& path);
  void save(const std::string& path, const std::string& comment = {}) const;

  /// Online decoding: start over in the rest state.
  void reset();
  /// One frame. f.valid == false (no arm) counts as evidence for rest. Returns the most
  /// probable phase (argmax of the phase posteriors).
  Phase step(const Features& f);
  /// Posterior of each phase after the last step().
  const std::array<double, kPhaseCount>& phase_posterior() const { return phase_post_; }

  /// Offline Viterbi decoding of a whole sequence (for evaluation and tests).
  std::vector<Phase> viterbi(const std::vector<Features>& seq) const;

  int state_count() const { return static_cast<int>(phase_of_state_.size()); }
  Phase phase_of_state(int s) const { return phase_of_state_[static_cast<std::size_t>(s)]; }
  const Eigen::MatrixXd& transitions() const { return a_; }
  const Eigen::MatrixXd& means() const { return mean_; }
  const Eigen::MatrixXd& variances() const { return var_; }
  /// Per state: probability that a frame has no arm (Features::valid == false). Trained
  /// from the data; a model file without it (older models) uses 1 for rest and 1e-3 for
  /// the other states.
  const Eigen::VectorXd& no_arm_probability() const { return p_no_arm_; }

 private:
  void build_topology(const std::array<int, kPhaseCount>& n);
  double feat(const Features& f, int d) const;
  double log_emission(int s, const Features& f) const;
  void set_log_tables();

  std::array<int, kPhaseCount> n_{};
  bool log_speed_ = true;          // emission over log(v + kSpeedOffset) (format 2); false = v (format 1 files)
  std::vector<Phase> phase_of_state_;
  std::vector<int> first_state_;   // per phase
  Eigen::MatrixXd a_;              // S x S transition probabilities
  Eigen::MatrixXd log_a_;
  Eigen::MatrixXd mean_;           // S x kDim
  Eigen::MatrixXd var_;            // S x kDim
  Eigen::VectorXd p_no_arm_;       // S
  Eigen::VectorXd log_no_arm_, log_arm_;
  Eigen::VectorXd alpha_, next_;
  std::array<double, kPhaseCount> phase_post_{};
};

}  // namespace att::core::pointing
