#include "core/showing/hold_tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

namespace att::core::showing {

namespace {
// Filtered velocity needs a few updates before it means anything.
constexpr int kMinUpdatesForSpeed = 4;
}  // namespace

bool HoldTracker::window_still() const {
  const std::size_t n = window_.size();
  if (n < 6) return false;
  const double span = window_.back().first - window_.front().first;
  if (span < 0.95 * p_.hold_time_s) return false;
  // Least-squares velocity (per axis).
  double tm = 0;
  Eigen::Vector3d zm = Eigen::Vector3d::Zero();
  for (const auto& [t, z] : window_) tm += t, zm += z;
  tm /= static_cast<double>(n), zm /= static_cast<double>(n);
  double stt = 0;
  Eigen::Vector3d stz = Eigen::Vector3d::Zero();
  for (const auto& [t, z] : window_) stt += (t - tm) * (t - tm), stz += (t - tm) * (z - zm);
  if (stt <= 0 || (stz / stt).norm() >= p_.max_hold_speed_m_s) return false;
  // Most centres near the per-axis median.
  Eigen::Vector3d med;
  std::vector<double> v(n);
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < n; ++i) v[i] = window_[i].second[k];
    std::nth_element(v.begin(), v.begin() + static_cast<long>(n / 2), v.end());
    med[k] = v[n / 2];
  }
  // The window must start still: its first samples already at the held position.
  const Eigen::Vector3d head = (window_[0].second + window_[1].second + window_[2].second) / 3.0;
  if ((head - med).norm() > 0.5 * p_.hold_radius_m) return false;
  std::size_t near = 0;
  for (const auto& [t, z] : window_) near += (z - med).norm() <= p_.hold_radius_m;
  return static_cast<double>(near) >= p_.hold_fraction * static_cast<double>(n);
}

void HoldTracker::predict(double dt) {
  if (dt <= 0) return;
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Identity();
  F.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity() * dt;
  const double q = p_.accel_sd_m_s2 * p_.accel_sd_m_s2;
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Q.block<3, 3>(0, 0) = I * (q * dt * dt * dt * dt / 4);
  Q.block<3, 3>(0, 3) = I * (q * dt * dt * dt / 2);
  Q.block<3, 3>(3, 0) = I * (q * dt * dt * dt / 2);
  Q.block<3, 3>(3, 3) = I * (q * dt * dt);
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
}

HoldTracker::Event HoldTracker::update(hal::Time t, const std::optional<Eigen::Vector3d>& z) {
  now_ = t;
  if (active_) {
    predict(hal::to_seconds(t - last_));
    last_ = t;
    const bool associated = z && (*z - x_.head<3>()).norm() < p_.gate_m;
    if (!associated) {
      if (hal::to_seconds(t - last_seen_) > p_.lost_after_s) active_ = false;
      still_since_.reset();  // a hold must be continuous
      if (active_) return Event::kNone;
    } else {
      const double r = p_.measurement_sd_m * p_.measurement_sd_m;
      Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
      H.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d S = H * P_ * H.transpose() + Eigen::Matrix3d::Identity() * r;
      const Eigen::Matrix<double, 6, 3> K = P_ * H.transpose() * S.inverse();
      x_ += K * (*z - H * x_);
      P_ = (Eigen::Matrix<double, 6, 6>::Identity() - K * H) * P_;
      last_seen_ = t;
      ++updates_;
      const double ts = hal::to_seconds(t - start_);
      window_.emplace_back(ts, *z);
      while (!window_.empty() && window_.front().first < ts - p_.hold_time_s - 1e-6) window_.pop_front();
    }
  }
  if (!active_) {
    if (!z) return Event::kNone;
    active_ = true;
    x_.setZero();
    x_.head<3>() = *z;
    P_.setIdentity();
    P_.block<3, 3>(0, 0) *= p_.measurement_sd_m * p_.measurement_sd_m;
    P_.block<3, 3>(3, 3) *= 1.0;  // 1 m/s sd: unknown initial velocity
    last_ = last_seen_ = start_ = t;
    still_since_.reset();
    fired_ = false;
    updates_ = 1;
    window_.clear();
    window_.emplace_back(0.0, *z);
    return Event::kNone;
  }
  const bool still = updates_ >= kMinUpdatesForSpeed && window_still();
  if (!still) {
    still_since_.reset();
  } else if (!still_since_) {
    still_since_ = start_ + hal::from_seconds(window_.front().first);  // the still window's start
  }
  if (fired_ && (x_.head<3>() - fired_at_).norm() > p_.rearm_distance_m) fired_ = false;
  if (still_since_ && !fired_) {
    fired_ = true;
    fired_at_ = x_.head<3>();
    return Event::kHoldStarted;
  }
  return Event::kNone;
}

double HoldTracker::held_s() const { return holding() ? hal::to_seconds(now_ - *still_since_) : 0.0; }
double HoldTracker::tracked_s() const { return active_ ? hal::to_seconds(now_ - start_) : 0.0; }

}  // namespace att::core::showing
