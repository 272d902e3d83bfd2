#include "core/pointing/hmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

namespace att::core::pointing {

namespace {
constexpr double kLog2Pi = 1.8378770664093453;
constexpr double kMinTransition = 1e-3;      // floor for allowed transitions after training
constexpr double kEmissionFloor = 1e-6;      // relative: one outlier frame must not flip the phase
constexpr double kNoArmOther = 1e-3;         // untrained models: P(no arm) outside rest
constexpr double kNoArmMin = 0.01, kNoArmMax = 0.99;  // trained P(no arm) clamped to this
// Variance floors of (r, phi, log speed); format 1 models (speed in m/s): 0.03^2.
const double kVarFloor[PhaseHmm::kDim] = {0.02 * 0.02, 0.04 * 0.04, 0.10 * 0.10};
constexpr double kVarFloorSpeed1 = 0.03 * 0.03;
constexpr const char* kFormat = "attentiond-pointing-hmm-2";   // third feature log(v + v0)
constexpr const char* kFormat1 = "attentiond-pointing-hmm-1";  // third feature v (m/s)
}  // namespace

double PhaseHmm::feat(const Features& f, int d) const {
  if (d == 0) return f.r_m;
  if (d == 1) return f.phi_rad;
  return log_speed_ ? std::log(f.v_m_s + kSpeedOffset) : f.v_m_s;
}

namespace {
}  // namespace

PhaseHmm::PhaseHmm() : PhaseHmm(std::array<int, kPhaseCount>{1, 3, 3, 3}) {}

PhaseHmm::PhaseHmm(const std::array<int, kPhaseCount>& n) { build_topology(n); }

void PhaseHmm::build_topology(const std::array<int, kPhaseCount>& n) {
  n_ = n;
  phase_of_state_.clear();
  first_state_.assign(kPhaseCount, 0);
  for (int k = 0; k < kPhaseCount; ++k) {
    if (n[static_cast<std::size_t>(k)] < 1) throw std::invalid_argument("PhaseHmm: every phase needs >= 1 state");
    first_state_[static_cast<std::size_t>(k)] = static_cast<int>(phase_of_state_.size());
    for (int i = 0; i < n[static_cast<std::size_t>(k)]; ++i) phase_of_state_.push_back(static_cast<Phase>(k));
  }
  const int s = state_count();
  a_ = Eigen::MatrixXd::Zero(s, s);
  for (int i = 0; i < s; ++i) {
    const int next = (i + 1) % s;  // last retraction state -> rest
    a_(i, i) = 0.9;
    a_(i, next) = 0.1;
  }
  mean_ = Eigen::MatrixXd::Zero(s, kDim);
  var_ = Eigen::MatrixXd::Ones(s, kDim);
  p_no_arm_ = Eigen::VectorXd::Constant(s, kNoArmOther);
  for (int i = 0; i < n[0]; ++i) p_no_arm_(i) = 1.0;
  alpha_ = Eigen::VectorXd::Zero(s);
  next_ = Eigen::VectorXd::Zero(s);
  set_log_tables();
  reset();
}

PhaseHmm PhaseHmm::default_model() {
  PhaseHmm m;
  const int s = m.state_count();
  for (int i = 0; i < s; ++i) {
    switch (m.phase_of_state(i)) {
      case Phase::kRest:
        m.mean_.row(i) << 0.75, 0.20, std::log(0.05 + kSpeedOffset);
        m.var_.row(i) << 0.15 * 0.15, 0.25 * 0.25, 0.8 * 0.8;
        m.a_(i, i) = 0.98;
        break;
      case Phase::kPreparation:
      case Phase::kRetraction:
        m.mean_.row(i) << 0.65, 0.80, std::log(0.70 + kSpeedOffset);
        m.var_.row(i) << 0.20 * 0.20, 0.50 * 0.50, 0.7 * 0.7;
        m.a_(i, i) = 0.85;
        break;
      case Phase::kHold:
        m.mean_.row(i) << 0.75, 1.40, std::log(0.05 + kSpeedOffset);
        m.var_.row(i) << 0.15 * 0.15, 0.45 * 0.45, 0.8 * 0.8;
        m.a_(i, i) = 0.95;
        break;
    }
    m.a_(i, (i + 1) % s) = 1.0 - m.a_(i, i);
  }
  m.set_log_tables();
  m.reset();
  return m;
}

void PhaseHmm::set_log_tables() {
  log_a_ = a_.unaryExpr([](double x) { return x > 0 ? std::log(x) : -std::numeric_limits<double>::infinity(); });
  const int s = state_count();
  log_no_arm_.resize(s);
  log_arm_.resize(s);
  for (int i = 0; i < s; ++i) {
    const double p = std::clamp(p_no_arm_(i), 0.0, 1.0);
    log_no_arm_(i) = p > 0 ? std::log(p) : -std::numeric_limits<double>::infinity();
    // Untrained models (P = 1 at rest) keep the old behaviour: no penalty on an arm.
    log_arm_(i) = p < 1.0 ? std::log(1.0 - p) : 0.0;
  }
}

double PhaseHmm::log_emission(int s, const Features& f) const {
  if (!f.valid) return log_no_arm_(s);
  double l = log_arm_(s);
  for (int d = 0; d < kDim; ++d) {
    const double diff = feat(f, d) - mean_(s, d);
    l -= 0.5 * (diff * diff / var_(s, d) + std::log(var_(s, d)) + kLog2Pi);
  }
  return l;
}

void PhaseHmm::reset() {
  alpha_.setZero();
  alpha_(first_state_[0]) = 1.0;
  phase_post_.fill(0.0);
  phase_post_[0] = 1.0;
}

Phase PhaseHmm::step(const Features& f) {
  const int s = state_count();
  double lmax = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < s; ++j) {
    next_(j) = log_emission(j, f);
    lmax = std::max(lmax, next_(j));
  }
  double total = 0;
  for (int j = 0; j < s; ++j) {
    double pred = 0;
    for (int i = 0; i < s; ++i) pred += alpha_(i) * a_(i, j);
    const double b = std::max(std::exp(next_(j) - lmax), kEmissionFloor);
    next_(j) = pred * b;
    total += next_(j);
  }
  if (!(total > 0) || !std::isfinite(total)) {
    reset();
    return Phase::kRest;
  }
  alpha_ = next_ / total;
  phase_post_.fill(0.0);
  for (int j = 0; j < s; ++j) phase_post_[static_cast<std::size_t>(phase_of_state(j))] += alpha_(j);
  int best = 0;
  for (int k = 1; k < kPhaseCount; ++k)
    if (phase_post_[static_cast<std::size_t>(k)] > phase_post_[static_cast<std::size_t>(best)]) best = k;
  return static_cast<Phase>(best);
}

std::vector<Phase> PhaseHmm::viterbi(const std::vector<Features>& seq) const {
  const int s = state_count();
  const int t_n = static_cast<int>(seq.size());
  std::vector<Phase> out(seq.size(), Phase::kRest);
  if (t_n == 0) return out;
  const double ninf = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd delta(t_n, s);
  Eigen::MatrixXi psi(t_n, s);
  for (int j = 0; j < s; ++j) delta(0, j) = (j == first_state_[0] ? 0.0 : ninf) + log_emission(j, seq[0]);
  for (int t = 1; t < t_n; ++t)
    for (int j = 0; j < s; ++j) {
      double best = ninf;
      int arg = 0;
      for (int i = 0; i < s; ++i) {
        const double v = delta(t - 1, i) + log_a_(i, j);
        if (v > best) {
          best = v;
          arg = i;
        }
      }
      delta(t, j) = best + log_emission(j, seq[static_cast<std::size_t>(t)]);
      psi(t, j) = arg;
    }
  int st = 0;
  delta.row(t_n - 1).maxCoeff(&st);
  for (int t = t_n - 1; t >= 0; --t) {
    out[static_cast<std::size_t>(t)] = phase_of_state(st);
    if (t > 0) st = psi(t, st);
  }
  return out;
}

void PhaseHmm::train(const std::vector<LabelledSequence>& data, int refine_iterations) {
  const int s = state_count();
  // State assignment per frame: initially each labelled phase run split evenly over its
  // states; then Viterbi constrained to the labelled phase (segmental k-means).
  std::vector<std::vector<int>> assign(data.size());
  std::size_t frames = 0;
  for (std::size_t q = 0; q < data.size(); ++q) {
    const auto& d = data[q];
    if (d.features.size() != d.labels.size()) throw std::invalid_argument("PhaseHmm::train: features/labels size mismatch");
    assign[q].assign(d.labels.size(), 0);
    std::size_t a = 0;
    while (a < d.labels.size()) {
      std::size_t b = a;
      while (b < d.labels.size() && d.labels[b] == d.labels[a]) ++b;
      const int k = static_cast<int>(d.labels[a]);
      const int nk = n_[static_cast<std::size_t>(k)];
      for (std::size_t t = a; t < b; ++t)
        assign[q][t] = first_state_[static_cast<std::size_t>(k)] +
                       static_cast<int>((t - a) * static_cast<std::size_t>(nk) / (b - a));
      a = b;
    }
    frames += d.labels.size();
  }
  if (frames == 0) throw std::invalid_argument("PhaseHmm::train: no training frames");

  Eigen::MatrixXd allowed = Eigen::MatrixXd::Zero(s, s);
  for (int i = 0; i < s; ++i) {
    allowed(i, i) = 1;
    allowed(i, (i + 1) % s) = 1;
  }
  auto estimate = [&]() {
    Eigen::MatrixXd cnt = Eigen::MatrixXd::Zero(s, s);
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(s, kDim), sq = Eigen::MatrixXd::Zero(s, kDim);
    Eigen::VectorXd n = Eigen::VectorXd::Zero(s), n_all = Eigen::VectorXd::Zero(s);
    for (std::size_t q = 0; q < data.size(); ++q) {
      const auto& d = data[q];
      for (std::size_t t = 0; t < d.features.size(); ++t) {
        const int st = assign[q][t];
        if (t > 0 && allowed(assign[q][t - 1], st) > 0) cnt(assign[q][t - 1], st) += 1;
        n_all(st) += 1;
        if (!d.features[t].valid) continue;
        for (int k = 0; k < kDim; ++k) {
          const double x = feat(d.features[t], k);
          sum(st, k) += x;
          sq(st, k) += x * x;
        }
        n(st) += 1;
      }
    }
    for (int i = 0; i < s; ++i) {
      if (n_all(i) >= 1) p_no_arm_(i) = std::clamp(1.0 - n(i) / n_all(i), kNoArmMin, kNoArmMax);
      if (n(i) >= 2) {
        for (int k = 0; k < kDim; ++k) {
          mean_(i, k) = sum(i, k) / n(i);
          const double floor = (k == 2 && !log_speed_) ? kVarFloorSpeed1 : kVarFloor[k];
          var_(i, k) = std::max(sq(i, k) / n(i) - mean_(i, k) * mean_(i, k), floor);
        }
      }
      double row = 0;
      for (int j = 0; j < s; ++j)
        if (allowed(i, j) > 0) row += cnt(i, j) + kMinTransition;
      for (int j = 0; j < s; ++j) a_(i, j) = allowed(i, j) > 0 ? (cnt(i, j) + kMinTransition) / row : 0.0;
    }
    set_log_tables();
  };
  estimate();
  const double ninf = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < refine_iterations; ++it) {
    for (std::size_t q = 0; q < data.size(); ++q) {
      const auto& d = data[q];
      const int t_n = static_cast<int>(d.features.size());
      if (t_n == 0) continue;
      Eigen::MatrixXd delta = Eigen::MatrixXd::Constant(t_n, s, ninf);
      Eigen::MatrixXi psi = Eigen::MatrixXi::Zero(t_n, s);
      auto ok = [&](int t, int j) { return phase_of_state(j) == d.labels[static_cast<std::size_t>(t)]; };
      for (int j = 0; j < s; ++j)
        if (ok(0, j)) delta(0, j) = log_emission(j, d.features[0]);
      for (int t = 1; t < t_n; ++t)
        for (int j = 0; j < s; ++j) {
          if (!ok(t, j)) continue;
          double best = ninf;
          int arg = -1;
          for (int i = 0; i < s; ++i) {
            // Label changes may violate the topology (label noise): allow any move
            // across a label boundary, the usual moves inside a run.
            const bool boundary = d.labels[static_cast<std::size_t>(t)] != d.labels[static_cast<std::size_t>(t - 1)];
            const double la = boundary ? 0.0 : log_a_(i, j);
            const double v = delta(t - 1, i) + la;
            if (v > best) {
              best = v;
              arg = i;
            }
          }
          if (arg < 0) continue;
          delta(t, j) = best + log_emission(j, d.features[static_cast<std::size_t>(t)]);
          psi(t, j) = arg;
        }
      int st = 0;
      delta.row(t_n - 1).maxCoeff(&st);
      if (!std::isfinite(delta(t_n - 1, st))) continue;
      for (int t = t_n - 1; t >= 0; --t) {
        assign[q][static_cast<std::size_t>(t)] = st;
        if (t > 0) st = psi(t, st);
      }
    }
    estimate();
  }
  reset();
}

void PhaseHmm::save(const std::string& path, const std::string& comment) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw std::runtime_error("cannot write HMM model '" + path + "'");
  fs << "format" << (log_speed_ ? kFormat : kFormat1);
  if (!comment.empty()) fs << "comment" << comment;
  fs << "features" << (log_speed_ ? "r_m phi_rad log(v_m_s+0.05)" : "r_m phi_rad v_m_s");
  fs << "states_per_phase" << std::vector<int>(n_.begin(), n_.end());
  cv::Mat a, m, v;
  cv::eigen2cv(a_, a);
  cv::eigen2cv(mean_, m);
  cv::eigen2cv(var_, v);
  fs << "transitions" << a << "means" << m << "variances" << v;
  fs << "no_arm_probability" << std::vector<double>(p_no_arm_.data(), p_no_arm_.data() + p_no_arm_.size());
}

PhaseHmm PhaseHmm::load(const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot parse HMM model '" + path + "': " + e.what());
  }
  if (!fs.isOpened()) throw std::runtime_error("cannot read HMM model '" + path + "'");
  std::string fmt;
  fs["format"] >> fmt;
  if (fmt != kFormat && fmt != kFormat1)
    throw std::runtime_error("HMM model '" + path + "': format is '" + fmt + "', expected " + kFormat + " or " + kFormat1);
  std::vector<int> n;
  fs["states_per_phase"] >> n;
  if (n.size() != kPhaseCount) throw std::runtime_error("HMM model '" + path + "': states_per_phase needs 4 entries");
  PhaseHmm h(std::array<int, kPhaseCount>{n[0], n[1], n[2], n[3]});
  h.log_speed_ = fmt == kFormat;
  cv::Mat a, m, v;
  fs["transitions"] >> a;
  fs["means"] >> m;
  fs["variances"] >> v;
  const int s = h.state_count();
  if (a.rows != s || a.cols != s || m.rows != s || m.cols != kDim || v.rows != s || v.cols != kDim)
    throw std::runtime_error("HMM model '" + path + "': matrix sizes do not match states_per_phase");
  cv::cv2eigen(a, h.a_);
  cv::cv2eigen(m, h.mean_);
  cv::cv2eigen(v, h.var_);
  if (!fs["no_arm_probability"].empty()) {
    std::vector<double> pn;
    fs["no_arm_probability"] >> pn;
    if (static_cast<int>(pn.size()) != s) throw std::runtime_error("HMM model '" + path + "': no_arm_probability needs one entry per state");
    for (int i = 0; i < s; ++i) {
      if (!(pn[static_cast<std::size_t>(i)] >= 0 && pn[static_cast<std::size_t>(i)] <= 1))
        throw std::runtime_error("HMM model '" + path + "': no_arm_probability must be in [0, 1]");
      h.p_no_arm_(i) = pn[static_cast<std::size_t>(i)];
    }
  }
  for (int i = 0; i < s; ++i)
    for (int k = 0; k < kDim; ++k)
      if (!(h.var_(i, k) > 0)) throw std::runtime_error("HMM model '" + path + "': variances must be > 0");
  h.set_log_tables();
  h.reset();
  return h;
}

}  // namespace att::core::pointing
