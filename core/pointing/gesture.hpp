#pragma once
// Gesture detection from per-frame arm observations (paper V-4, V-5): the phase HMM is
// stepped once per frame; a run of PhaseParams::min_hold_frames hold frames reports one
// gesture whose rays are averaged over that run and matched to the targets. Separate
// from the image pipeline so that evaluation can replay recorded observations with
// another model. Not thread-safe; no allocation per frame (except the returned gesture).
#include <array>
#include <optional>
#include <vector>

#include "core/pointing/hmm.hpp"
#include "core/pointing/params.hpp"
#include "core/pointing/types.hpp"

namespace att::core::pointing {

/// One frame's arm observation, odometry frame. features.valid == false: no arm.
struct ArmObservation {
  hal::Time stamp{};
  std::uint64_t seq = 0;
  Features features;
  Eigen::Vector3d head_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d shoulder_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_m = Eigen::Vector3d::Zero();
  /// Arm::hand_at_border / Arm::border_points of the arm (the hand may be clipped by the
  /// image border).
  bool hand_at_border = false;
  int arm_border_points = 0;
  bool hand_cut = false;  ///< Arm::hand_cut: the hand is no free end of the arm
  /// Distance camera -> hand (optical frame), for PhaseParams::hold_spread_with_range;
  /// 0 = unknown (the fixed spread; records written before this field).
  double hand_range_m = 0;
};

/// Not in the paper: the hand position behind the HMM features (PhaseParams::
/// hand_median_frames): the per-axis median of the last `median_frames` raw hands, and
/// the speed of that median hand over `velocity_frames` frames (time from the stamps).
/// A single wrong hand (another end of the arm segment) does not move the median, and
/// the frame-to-frame noise of a still hand at 3-4 m no longer looks like motion.
/// median_frames 1 = the raw hand. Fixed-size rings, no allocation.
class HandFilter {
 public:
  static constexpr int kMaxFrames = 15;
  explicit HandFilter(int median_frames = 3, int velocity_frames = 3);
  void reset();
  /// A frame with an arm: its raw hand (odom) at time t_s. Returns the filtered hand.
  /// median_frames > 0 overrides the constructor's window for this frame (1..kMaxFrames).
  const Eigen::Vector3d& add(const Eigen::Vector3d& hand_m, double t_s, int median_frames = 0);
  /// The window for a hand at `range_m` from the camera (PhaseParams::hand_median_frames
  /// up to ref_range_m, then growing with range^2, odd, <= kMaxFrames).
  static int window_for_range(int base_frames, double ref_range_m, double range_m);
  /// Speed of the filtered hand over the last velocity_frames frames (0 until two frames).
  double speed_m_s() const { return speed_; }
  const Eigen::Vector3d& hand() const { return filtered_; }
  int frames() const { return raw_n_; }

 private:
  int median_frames_, velocity_frames_;
  std::array<Eigen::Vector3d, kMaxFrames> raw_{};
  std::array<Eigen::Vector3d, kMaxFrames + 1> hist_{};
  std::array<double, kMaxFrames + 1> t_{};
  int raw_n_ = 0, raw_head_ = 0, hist_n_ = 0, hist_head_ = 0;
  Eigen::Vector3d filtered_ = Eigen::Vector3d::Zero();
  double speed_ = 0;
};

class GestureDetector {
 public:
  GestureDetector(PhaseParams phase, TargetParams target, PhaseHmm model);
  /// One frame. Returns a gesture at the frame that confirms a hold phase (once per hold).
  std::optional<PointingGesture> update(const ArmObservation& o, const std::vector<Target>& targets);
  void reset();
  Phase phase() const { return phase_; }  ///< decoded phase of the last frame (hold if the hold posterior wins)
  const std::array<double, kPhaseCount>& posterior() const { return hmm_.phase_posterior(); }
  int hold_run() const { return hold_run_; }
  const PhaseHmm& model() const { return hmm_; }

 private:
  PhaseParams pp_;
  TargetParams tp_;
  PhaseHmm hmm_;
  Phase phase_ = Phase::kRest;
  int hold_run_ = 0;
  int gap_ = 0;  ///< consecutive frames without the hold posterior
  bool reported_ = false;
  Eigen::Vector3d sum_head_, sum_elbow_, sum_hand_, sum_shoulder_;
  int sum_n_ = 0;
  // The last frames of the hold run (ring; PhaseParams::hold_max_hand_spread_m > 0).
  static constexpr int kWindowMax = 64;
  std::array<ArmObservation, kWindowMax> win_{};
  int win_n_ = 0, win_head_ = 0;
  bool window_stable(int n) const;
};

}  // namespace att::core::pointing
