#include "core/pointing/gesture.hpp"

#include <algorithm>

namespace att::core::pointing {

HandFilter::HandFilter(int median_frames, int velocity_frames)
    : median_frames_(std::clamp(median_frames, 1, kMaxFrames)), velocity_frames_(std::clamp(velocity_frames, 1, kMaxFrames)) {}

int HandFilter::window_for_range(int base_frames, double ref_range_m, double range_m) {
  const int b = std::clamp(base_frames, 1, kMaxFrames);
  if (b <= 1 || !(ref_range_m > 0) || !(range_m > ref_range_m)) return b;
  const double s = (range_m / ref_range_m) * (range_m / ref_range_m);
  int m = static_cast<int>(std::lround(b * s));
  if (m % 2 == 0) ++m;
  return std::clamp(m, b, kMaxFrames);
}

void HandFilter::reset() {
  raw_n_ = raw_head_ = hist_n_ = hist_head_ = 0;
  filtered_ = Eigen::Vector3d::Zero();
  speed_ = 0;
}

const Eigen::Vector3d& HandFilter::add(const Eigen::Vector3d& hand_m, double t_s, int median_frames) {
  raw_[static_cast<std::size_t>(raw_head_)] = hand_m;
  raw_head_ = (raw_head_ + 1) % kMaxFrames;
  raw_n_ = std::min(raw_n_ + 1, kMaxFrames);
  const int m_frames = median_frames > 0 ? std::min(median_frames, kMaxFrames) : median_frames_;
  const int n = std::min(raw_n_, m_frames);  // the last n raw hands
  if (n == 1) {
    filtered_ = hand_m;
  } else {
    std::array<double, kMaxFrames> c{};
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < n; ++k)
        c[static_cast<std::size_t>(k)] = raw_[static_cast<std::size_t>((raw_head_ - 1 - k + kMaxFrames) % kMaxFrames)][a];
      const int mid = n / 2;
      std::nth_element(c.begin(), c.begin() + mid, c.begin() + n);
      double m = c[static_cast<std::size_t>(mid)];
      if (n % 2 == 0) m = 0.5 * (m + *std::max_element(c.begin(), c.begin() + mid));  // even: mean of the middle two
      filtered_[a] = m;
    }
  }
  constexpr int kRing = kMaxFrames + 1;
  hist_[static_cast<std::size_t>(hist_head_)] = filtered_;
  t_[static_cast<std::size_t>(hist_head_)] = t_s;
  hist_head_ = (hist_head_ + 1) % kRing;
  hist_n_ = std::min(hist_n_ + 1, kRing);
  speed_ = 0;
  const int k = std::min(velocity_frames_, hist_n_ - 1);
  if (k >= 1) {
    const int old = (hist_head_ - 1 - k + 2 * kRing) % kRing;
    const double dt = t_s - t_[static_cast<std::size_t>(old)];
    speed_ = dt > 1e-6 ? (filtered_ - hist_[static_cast<std::size_t>(old)]).norm() / dt : 0.0;
  }
  return filtered_;
}

GestureDetector::GestureDetector(PhaseParams phase, TargetParams target, PhaseHmm model)
    : pp_(phase), tp_(target), hmm_(std::move(model)) {
  reset();
}

void GestureDetector::reset() {
  hmm_.reset();
  phase_ = Phase::kRest;
  hold_run_ = 0;
  gap_ = 1 << 20;
  reported_ = false;
  sum_n_ = 0;
  sum_head_ = sum_elbow_ = sum_hand_ = sum_shoulder_ = Eigen::Vector3d::Zero();
  win_n_ = win_head_ = 0;
}

bool GestureDetector::window_stable(int n) const {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) mean += win_[static_cast<std::size_t>((win_head_ - 1 - k + kWindowMax) % kWindowMax)].hand_m;
  mean /= n;
  // The hand's depth noise grows with range^2 (NoiseModel); so does the spread allowed
  // beyond hand_median_ref_range_m (PhaseParams::hold_spread_with_range).
  double scale = 1;
  if (pp_.hold_spread_with_range && pp_.hand_median_ref_range_m > 0) {
    double range = 0;
    for (int k = 0; k < n; ++k)
      range = std::max(range, win_[static_cast<std::size_t>((win_head_ - 1 - k + kWindowMax) % kWindowMax)].hand_range_m);
    const double q = range / pp_.hand_median_ref_range_m;
    scale = std::max(1.0, q * q);
  }
  const double lim = pp_.hold_max_hand_spread_m * scale;
  const double lim2 = lim * lim;
  for (int k = 0; k < n; ++k)
    if ((win_[static_cast<std::size_t>((win_head_ - 1 - k + kWindowMax) % kWindowMax)].hand_m - mean).squaredNorm() > lim2)
      return false;
  return true;
}

std::optional<PointingGesture> GestureDetector::update(const ArmObservation& o, const std::vector<Target>& targets) {
  phase_ = hmm_.step(o.features);
  const bool hold_post = hmm_.phase_posterior()[static_cast<std::size_t>(Phase::kHold)] > pp_.hold_posterior_min;
  if (hold_post) phase_ = Phase::kHold;
  if (!hold_post) {
    // A short dip of the hold posterior neither counts nor ends the hold run (nor, after
    // a report, re-arms the detector: one gesture per hold phase); a longer one ends it.
    gap_ = std::min(gap_ + 1, 1 << 20);
    if (gap_ > pp_.hold_gap_frames) {
      hold_run_ = 0;
      sum_n_ = 0;
      win_n_ = 0;
      sum_head_ = sum_elbow_ = sum_hand_ = sum_shoulder_ = Eigen::Vector3d::Zero();
    }
    if (gap_ > std::max(pp_.hold_gap_frames, pp_.rearm_frames)) reported_ = false;
    return std::nullopt;
  }
  gap_ = 0;
  if (!o.features.valid) return std::nullopt;  // a frame without an arm inside a hold neither counts nor ends it
  // A clipped hand is no hand: such a frame neither counts nor ends the run either.
  if (pp_.reject_hand_at_border && o.hand_at_border) return std::nullopt;
  if (pp_.reject_cut_hand && o.hand_cut) return std::nullopt;  // likewise a hand that is a cut
  ++hold_run_;
  if (reported_) return std::nullopt;
  const int need = std::clamp(pp_.min_hold_frames, 1, kWindowMax);
  if (pp_.hold_max_hand_spread_m > 0) {
    // Rays from the last `need` frames, once the hand has come to rest in them.
    win_[static_cast<std::size_t>(win_head_)] = o;
    win_head_ = (win_head_ + 1) % kWindowMax;
    win_n_ = std::min(win_n_ + 1, kWindowMax);
    if (win_n_ < need || !window_stable(need)) return std::nullopt;
    sum_head_ = sum_elbow_ = sum_hand_ = sum_shoulder_ = Eigen::Vector3d::Zero();
    for (int k = 0; k < need; ++k) {
      const ArmObservation& w = win_[static_cast<std::size_t>((win_head_ - 1 - k + kWindowMax) % kWindowMax)];
      sum_head_ += w.head_m;
      sum_hand_ += w.hand_m;
      sum_elbow_ += w.elbow_m;
      sum_shoulder_ += w.shoulder_m;
    }
    sum_n_ = need;
  } else {
    sum_head_ += o.head_m;
    sum_hand_ += o.hand_m;
    sum_elbow_ += o.elbow_m;
    sum_shoulder_ += o.shoulder_m;
    ++sum_n_;
    if (hold_run_ < pp_.min_hold_frames) return std::nullopt;
  }
  reported_ = true;
  PointingGesture g;
  g.stamp = o.stamp;
  g.seq = o.seq;
  const double inv = 1.0 / sum_n_;
  g.head_m = sum_head_ * inv;
  g.hand_m = sum_hand_ * inv;
  g.elbow_m = sum_elbow_ * inv;
  g.shoulder_m = sum_shoulder_ * inv;
  g.hold_frames = sum_n_;
  g.eye_hand = Ray{g.head_m, (g.hand_m - g.head_m).normalized()};
  g.elbow_hand = Ray{g.elbow_m, (g.hand_m - g.elbow_m).normalized()};
  g.eye_hand_target = match_target(g.eye_hand, targets, tp_.max_distance_m);
  g.elbow_hand_target = match_target(g.elbow_hand, targets, tp_.max_distance_m);
  g.target = tp_.use_eye_hand ? g.eye_hand_target : g.elbow_hand_target;
  return g;
}

}  // namespace att::core::pointing
