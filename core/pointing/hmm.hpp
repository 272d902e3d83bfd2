#pragma once
// Gesture-phase HMM (paper V-4): left-to-right HMMs for preparation, hold and
// retraction, composed in that order with a rest state before and after (topology of
// the paper's ref. [15]):
//
//   rest -> prep_1 -> .. -> prep_n -> hold_1 -> .. -> hold_m -> retr_1 -> .. -> retr_k -> rest
//
// every state with a self loop. Emissions: one diagonal Gaussian per state over the
// feature vector f = (r_m, phi_rad, v_m_s). Training is supervised from per-frame phase
// labels (the simulator's GesturePhase): each labelled phase segment is split evenly over
// its states, then refined by Viterbi re-estimation constrained to the labels
// (segmental k-means). Decoding is online (forward algorithm, one step per frame).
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
  /// Default topology: 1 rest, 3 preparation, 2 hold, 3 retraction states; untrained
  /// (hand-set emissions good enough for tests, see default_model()).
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

 private:
  void build_topology(const std::array<int, kPhaseCount>& n);
  double log_emission(int s, const Features& f) const;
  void set_log_tables();

  std::array<int, kPhaseCount> n_{};
  std::vector<Phase> phase_of_state_;
  std::vector<int> first_state_;   // per phase
  Eigen::MatrixXd a_;              // S x S transition probabilities
  Eigen::MatrixXd log_a_;
  Eigen::MatrixXd mean_;           // S x kDim
  Eigen::MatrixXd var_;            // S x kDim
  Eigen::VectorXd alpha_, next_;
  std::array<double, kPhaseCount> phase_post_{};
};

}  // namespace att::core::pointing
