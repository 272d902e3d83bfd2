#include "core/showing/hold_tracker.hpp"

#include <Eigen/Dense>

namespace att::core::showing {

namespace {
// Filtered velocity needs a few updates before it means anything.
constexpr int kMinUpdatesForSpeed = 4;
}  // namespace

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
    return Event::kNone;
  }
  const bool still = updates_ >= kMinUpdatesForSpeed && speed() < p_.max_hold_speed_m_s;
  if (!still) {
    still_since_.reset();
  } else if (!still_since_) {
    still_since_ = t;
  }
  if (fired_ && (x_.head<3>() - fired_at_).norm() > p_.rearm_distance_m) fired_ = false;
  if (still_since_ && !fired_ && hal::to_seconds(t - *still_since_) >= p_.hold_time_s) {
    fired_ = true;
    fired_at_ = x_.head<3>();
    return Event::kHoldStarted;
  }
  return Event::kNone;
}

double HoldTracker::held_s() const { return holding() ? hal::to_seconds(now_ - *still_since_) : 0.0; }
double HoldTracker::tracked_s() const { return active_ ? hal::to_seconds(now_ - start_) : 0.0; }

}  // namespace att::core::showing
