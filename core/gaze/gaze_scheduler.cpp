#include "core/gaze/gaze_scheduler.hpp"

#include <algorithm>
#include <cmath>

namespace att::core::gaze {

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

const char* to_string(GazeDecision::Mode m) {
  switch (m) {
    case GazeDecision::Mode::kIdle: return "idle";
    case GazeDecision::Mode::kScheduled: return "scheduled";
    case GazeDecision::Mode::kLookAtPerson: return "look_at_person";
    case GazeDecision::Mode::kLookAtPoint: return "look_at_point";
    case GazeDecision::Mode::kGesture: return "gesture";
  }
  return "?";
}

double angle_score(double track_yaw_rad, double view_yaw_rad) {
  return 1.0 - std::abs(wrap(track_yaw_rad - view_yaw_rad)) / M_PI;
}

double communication_score(const Eigen::Vector2d& pos, const GazeParams& p) {
  const double d = std::max(0.0, (pos - Eigen::Vector2d(p.comm_center_x_m, p.comm_center_y_m)).norm() - p.comm_radius_m);
  return std::exp(-d / std::max(1e-6, p.comm_falloff_m));
}

double verification_score(const people::Track& t, const GazeParams& p) {
  if (t.state != people::TrackState::kVerified || p.target_verifications <= 0) return 0.0;
  return std::clamp(static_cast<double>(p.target_verifications - t.verifications) / p.target_verifications, 0.0, 1.0);
}

double unviewed_score(const people::Track& t) { return t.times_viewed == 0 ? 1.0 : 0.0; }

double discount_score(const people::Track& t, const GazeParams& p) {
  if (t.state == people::TrackState::kVerified || p.discount_views <= 0) return 0.0;
  return std::min(1.0, static_cast<double>(t.times_viewed) / p.discount_views);
}

GazeScheduler::GazeScheduler(GazeParams params, hal::RobotGeometry geometry) : p_(params), g_(geometry) {
  const std::array<double, hal::kJointCount> zero{};
  head_base_ = g_.base_to_head(zero).translation();
}

double GazeScheduler::importance(const people::Track& t, double view_yaw) const {
  const double yaw = std::atan2(t.position_base_m.y() - head_base_.y(), t.position_base_m.x() - head_base_.x());
  return p_.w_angle * angle_score(yaw, view_yaw) + p_.w_communication * communication_score(t.position_base_m, p_) +
         p_.w_verification * verification_score(t, p_) + p_.w_unviewed * unviewed_score(t) -
         p_.w_discount * discount_score(t, p_);
}

void GazeScheduler::look_at_person(std::uint32_t id, hal::Time until) {
  look_kind_ = LookAt::kPerson;
  look_id_ = id;
  look_until_ = until;
}

void GazeScheduler::look_at_point(const Eigen::Vector3d& p, hal::Time until) {
  look_kind_ = LookAt::kPoint;
  look_point_odom_ = p;
  look_until_ = until;
}

void GazeScheduler::cancel_look_at() { look_kind_ = LookAt::kNone; }

void GazeScheduler::set_gesture_focus(const std::vector<Eigen::Vector3d>& pts, hal::Time until) {
  gesture_n_ = static_cast<int>(std::min<std::size_t>(2, pts.size()));
  for (int i = 0; i < gesture_n_; ++i) gesture_pts_[static_cast<std::size_t>(i)] = pts[static_cast<std::size_t>(i)];
  gesture_until_ = until;
}

void GazeScheduler::attend_gesture(const Eigen::Vector3d& head, const Eigen::Vector3d& hand, hal::Time until) {
  gesture_n_ = 2;
  gesture_pts_[0] = head;
  gesture_pts_[1] = hand;
  gesture_until_ = until;
}

void GazeScheduler::clear_gesture_focus() { gesture_n_ = 0; }

Eigen::Vector2d GazeScheduler::angles(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - head_base_;
  const double yaw = std::atan2(d.y(), d.x());
  const double tilt = std::atan2(-d.z(), std::max(0.05, d.head<2>().norm()));  // positive = down
  return {yaw, tilt};
}

std::array<double, hal::kJointCount> GazeScheduler::from_angles(double yaw, double tilt) const {
  const auto& L = g_.limits;
  auto clampj = [&](std::size_t j, double v) { return std::clamp(v, L[j].min_rad, L[j].max_rad); };
  std::array<double, hal::kJointCount> q{};
  q[0] = clampj(0, p_.torso_share * yaw);
  q[1] = clampj(1, yaw - q[0]);
  q[0] = clampj(0, yaw - q[1]);  // pan saturated: the torso takes the rest
  q[2] = clampj(2, tilt);
  return q;
}

std::array<double, hal::kJointCount> GazeScheduler::aim(const Eigen::Vector3d& p_base) const {
  const Eigen::Vector2d a = angles(p_base);
  return from_angles(a.x(), a.y());
}

std::array<double, hal::kJointCount> GazeScheduler::aim_gesture() const {
  const double hx = std::max(0.0, 0.5 * p_.tof_hfov_rad - p_.fov_margin_rad);
  const double hy = std::max(0.0, 0.5 * p_.tof_vfov_rad - p_.fov_margin_rad);
  // Where the view centre goes, given the points' angles (a0 first): the middle of both,
  // or, if they do not fit, such that the first point stays just inside.
  auto centre = [&](const Eigen::Vector2d& a0, const Eigen::Vector2d* a1) {
    if (!a1) return a0;
    Eigen::Vector2d c = 0.5 * (a0 + *a1);
    const double dx = wrap(a1->x() - a0.x()), dy = a1->y() - a0.y();
    if (std::abs(dx) > 2 * hx) c.x() = a0.x() + std::copysign(hx, dx);
    if (std::abs(dy) > 2 * hy) c.y() = a0.y() + std::copysign(hy, dy);
    return c;
  };
  // First guess from the neck (joint angles ~ view angles).
  const Eigen::Vector2d g0 = angles(gesture_pts_[0]);
  const Eigen::Vector2d g1 = angles(gesture_pts_[1]);
  const Eigen::Vector2d c0 = centre(g0, gesture_n_ == 2 ? &g1 : nullptr);
  double yaw = c0.x(), tilt = c0.y();
  std::array<double, hal::kJointCount> q = from_angles(yaw, tilt);
  // Refine through the ToF camera's real pose (it sits in front of the tilt axis): the
  // points' angles in the optical frame (x right, y down) should be centred.
  for (int it = 0; it < 4; ++it) {
    const Eigen::Isometry3d tof_T_base = g_.base_to_tof_optical(q).inverse();
    Eigen::Vector2d a[2];
    bool in_front = true;
    for (int i = 0; i < gesture_n_; ++i) {
      const Eigen::Vector3d o = tof_T_base * gesture_pts_[static_cast<std::size_t>(i)];
      if (o.z() < 0.05) in_front = false;
      // as view angles: yaw to the left, tilt down
      a[i] = Eigen::Vector2d(-std::atan2(o.x(), o.z()), std::atan2(o.y(), o.z()));
    }
    if (!in_front) break;
    const Eigen::Vector2d off = centre(a[0], gesture_n_ == 2 ? &a[1] : nullptr);
    if (off.norm() < 1e-4) break;
    yaw = wrap(q[0] + q[1] + off.x());
    tilt = q[2] + off.y();
    q = from_angles(yaw, tilt);
  }
  return q;
}

hal::JointCommand GazeScheduler::command(hal::Time t, const std::array<double, hal::kJointCount>& q) const {
  hal::JointCommand c;
  c.header.stamp = t;
  c.target_rad = q;
  for (std::size_t j = 0; j < hal::kJointCount; ++j) c.max_velocity_rad_s[j] = p_.velocity_scale * g_.limits[j].max_velocity_rad_s;
  c.hold = false;
  return c;
}

GazeDecision GazeScheduler::update(hal::Time t, const people::Tracks& tracks,
                                   const std::array<double, hal::kJointCount>& q_now, const Eigen::Isometry3d& odom_T_base) {
  GazeDecision d;
  auto head_point = [&](const people::Track& tr) {
    const double z = tr.face_height_m > 0 ? tr.face_height_m : p_.default_head_height_m;
    return Eigen::Vector3d(tr.position_base_m.x(), tr.position_base_m.y(), z);
  };
  auto find = [&](std::uint32_t id) -> const people::Track* {
    for (const auto& tr : tracks)
      if (tr.id == id) return &tr;
    return nullptr;
  };
  auto finish = [&](GazeDecision::Mode mode, const Eigen::Vector3d& aim_pt) {
    d.mode = mode;
    d.aim_base_m = aim_pt;
    d.command = command(t, aim(aim_pt));
    return d;
  };

  // 1. look_at override
  if (look_kind_ != LookAt::kNone && t >= look_until_) look_kind_ = LookAt::kNone;
  if (look_kind_ == LookAt::kPoint) return finish(GazeDecision::Mode::kLookAtPoint, odom_T_base.inverse() * look_point_odom_);
  if (look_kind_ == LookAt::kPerson) {
    if (const people::Track* tr = find(look_id_)) {
      d.target = tr->id;
      return finish(GazeDecision::Mode::kLookAtPerson, head_point(*tr));
    }
    // person lost: fall through to the schedule until the override expires
  }

  // 2. gesture focus: keep the points inside the ToF field of view
  if (gesture_n_ > 0 && t >= gesture_until_) gesture_n_ = 0;
  if (gesture_n_ > 0) {
    d.mode = GazeDecision::Mode::kGesture;
    d.aim_base_m = gesture_pts_[0];
    d.command = command(t, aim_gesture());
    return d;
  }

  // 3. the schedule
  const people::Track* cur = current_ ? find(*current_) : nullptr;
  const bool dwell_over = cur && hal::to_seconds(t - selected_at_) >= p_.dwell_s;
  if (!cur || dwell_over) {
    if (dwell_over) d.viewed = *current_;  // a full visit: report it
    const double view_yaw = q_now[0] + q_now[1];
    const people::Track* best = nullptr;
    double best_imp = -1e300;
    for (const auto& tr : tracks) {
      if ((tr.position_base_m - head_base_.head<2>()).norm() > p_.max_range_m) continue;
      // the visit just reported is not counted in tr yet: treat it as viewed
      people::Track tv = tr;
      if (d.viewed && tr.id == *d.viewed) ++tv.times_viewed;
      const double imp = importance(tv, view_yaw);
      if (imp > best_imp) {
        best_imp = imp;
        best = &tr;
      }
    }
    cur = best;
    current_ = best ? std::optional<std::uint32_t>(best->id) : std::nullopt;
    selected_at_ = t;
    d.importance = best ? best_imp : 0.0;
  } else {
    d.importance = importance(*cur, q_now[0] + q_now[1]);
  }
  if (!cur) return finish(GazeDecision::Mode::kIdle, head_base_ + Eigen::Vector3d(2.0, 0, 0));
  d.target = cur->id;
  return finish(GazeDecision::Mode::kScheduled, head_point(*cur));
}

}  // namespace att::core::gaze
