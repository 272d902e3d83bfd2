#include "core/tracking/person_tracker.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace att::core::tracking {

using people::Detection;
using people::Detections;

namespace {

Eigen::Matrix2d yaw_of(const Eigen::Isometry3d& T) {
  // planar rotation: project the 3D rotation onto the xy plane via its yaw
  const Eigen::Matrix3d R = T.linear();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Eigen::Rotation2Dd(yaw).toRotationMatrix();
}

void transform_into(const Detections& in, const Eigen::Isometry3d& T, Detections& out) {
  const Eigen::Matrix2d R = yaw_of(T);
  const Eigen::Vector2d tr = T.translation().head<2>();
  out.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    out[i] = in[i];
    out[i].position_m = R * in[i].position_m + tr;
    out[i].covariance_m2 = R * in[i].covariance_m2 * R.transpose();
  }
}

}  // namespace

void to_base(const Detections& in_laser, const Eigen::Isometry3d& base_T_laser, Detections& out_base) {
  transform_into(in_laser, base_T_laser, out_base);
}

Detections to_base(const Detections& in_laser, const Eigen::Isometry3d& base_T_laser) {
  Detections out;
  transform_into(in_laser, base_T_laser, out);
  return out;
}

PersonTracker::PersonTracker(TrackerParams params) : p_(params) {
  tracks_.reserve(128);
  seeds_.reserve(128);
}

void PersonTracker::predict(Hyp& h, double dt) const {
  if (dt <= 0) return;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = dt;
  F(1, 3) = dt;
  if (!h.was_detected && p_.coast_velocity_tau_s > 0 && seeding()) {
    // coasting: velocity decays towards zero (exact integral of v0 exp(-t/tau))
    const double a = std::exp(-dt / p_.coast_velocity_tau_s);
    F(2, 2) = F(3, 3) = a;
    F(0, 2) = F(1, 3) = p_.coast_velocity_tau_s * (1.0 - a);
  }
  const double q = p_.accel_noise_m_s2 * p_.accel_noise_m_s2;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = Q(1, 1) = q * dt4 / 4;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q * dt3 / 2;
  Q(2, 2) = Q(3, 3) = q * dt2;
  h.x = F * h.x;
  h.P = F * h.P * F.transpose() + Q;
}

double PersonTracker::mahalanobis2(const Hyp& h, const Eigen::Vector2d& z, const Eigen::Matrix2d& R) const {
  const Eigen::Vector2d y = z - h.x.head<2>();
  if (y.norm() > p_.max_gate_m) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d S = h.P.topLeftCorner<2, 2>() + R;
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  if (det <= 0) return std::numeric_limits<double>::infinity();
  // closed-form 2x2 inverse
  return (S(1, 1) * y.x() * y.x() - (S(0, 1) + S(1, 0)) * y.x() * y.y() + S(0, 0) * y.y() * y.y()) / det;
}

void PersonTracker::correct(Hyp& h, const Eigen::Vector2d& z, const Eigen::Matrix2d& R) const {
  const Eigen::Vector2d y = z - h.x.head<2>();
  const Eigen::Matrix2d S = h.P.topLeftCorner<2, 2>() + R;
  const Eigen::Matrix<double, 4, 2> PHt = h.P.leftCols<2>();
  const Eigen::Matrix<double, 4, 2> K = PHt * S.inverse();
  h.x += K * y;
  // Joseph form keeps P symmetric positive definite.
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  H(0, 0) = H(1, 1) = 1;
  const Eigen::Matrix4d IKH = Eigen::Matrix4d::Identity() - K * H;
  h.P = IKH * h.P * IKH.transpose() + K * R * K.transpose();
  const double v = h.x.tail<2>().norm();
  if (v > p_.max_speed_m_s) h.x.tail<2>() *= p_.max_speed_m_s / v;
}

bool PersonTracker::clear_of_tracks(const Eigen::Vector2d& pos) const {
  for (const Hyp& h : tracks_)
    if ((h.x.head<2>() - pos).norm() < p_.new_track_clearance_m) return false;
  return true;
}

void PersonTracker::create(const Eigen::Vector2d& pos, const Eigen::Matrix2d& R, hal::Time t) {
  Hyp h;
  h.x << pos, 0, 0;
  h.P.setZero();
  h.P.topLeftCorner<2, 2>() = R;
  h.P(2, 2) = h.P(3, 3) = p_.init_velocity_sd_m_s * p_.init_velocity_sd_m_s;
  h.track.id = next_id_++;
  h.track.state = people::TrackState::kCandidate;
  h.track.first_seen = t;
  h.track.last_detected = t;
  h.track.detection_rate = 1.0;
  h.detected = true;
  tracks_.push_back(h);
}

void PersonTracker::set_leg_scan(const hal::LaserScan* scan, const Eigen::Isometry3d& base_T_laser) {
  scan_ = scan;
  base_T_laser_ = base_T_laser;
}

PersonTracker::Evidence PersonTracker::scan_evidence(const Hyp& h, Eigen::Vector2d& support_odom) const {
  const hal::LaserScan& sc = *scan_;
  const std::size_t n = sc.ranges_m.size();
  if (n < 2 || !(sc.angle_increment_rad > 0)) return Evidence::kUnknown;
  // odom <- laser (planar)
  const Eigen::Matrix2d Rob = yaw_of(odom_T_base_), Rbl = yaw_of(base_T_laser_);
  const Eigen::Matrix2d R = Rob * Rbl;
  const Eigen::Vector2d tr = Rob * base_T_laser_.translation().head<2>() + odom_T_base_.translation().head<2>();
  const Eigen::Vector2d pl = R.transpose() * (h.x.head<2>() - tr);
  const double r = pl.norm();
  if (r < 0.1 || r > sc.range_max_m) return Evidence::kUnknown;
  const double b = std::atan2(pl.y(), pl.x());
  const double inc = sc.angle_increment_rad;
  const double c = (b - sc.angle_min_rad) / inc;
  if (c < 0 || c > static_cast<double>(n - 1)) return Evidence::kUnknown;
  const double rad = p_.evidence_radius_m;
  const double a_in = std::atan2(rad, r), a_out = std::atan2(std::max(p_.evidence_ring_m, rad), r);
  const long lo = std::max(0L, static_cast<long>(std::floor(c - a_out / inc)));
  const long hi = std::min(static_cast<long>(n) - 1, static_cast<long>(std::ceil(c + a_out / inc)));
  int occ = 0, n_in = 0, through_in = 0;
  bool through_left = false, through_right = false;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), occ_first = Eigen::Vector2d::Zero(), occ_last = occ_first;
  for (long i = lo; i <= hi; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double ang = sc.angle(k);
    const double da = ang - b;
    const bool inner = std::abs(da) <= a_in;
    double ri = sc.ranges_m[k];
    if (!sc.valid(k)) {
      if (std::isinf(ri) || ri > sc.range_max_m) ri = std::numeric_limits<double>::infinity();
      else continue;  // NaN or below the minimum range: no information
    }
    if (inner) ++n_in;
    if (std::isfinite(ri)) {
      const Eigen::Vector2d q(ri * std::cos(ang), ri * std::sin(ang));
      if ((q - pl).norm() < rad) {
        if (occ == 0) occ_first = q;
        occ_last = q;
        ++occ;
        sum += q;
        continue;
      }
    }
    if (ri > r + rad) {
      if (inner) ++through_in;
      else if (da < 0) through_right = true;
      else through_left = true;
    }
  }
  // the supporting points must be at least leg-wide (a table or chair leg is thinner)
  const double width = occ >= 2 ? (occ_last - occ_first).norm() : 0.0;
  if (occ >= 2 && width >= p_.evidence_min_width_m && through_left && through_right) {
    const Eigen::Vector2d m = sum / occ;
    const double mr = m.norm();
    // the scanner sees the front of the legs; the body centre is a little behind
    const Eigen::Vector2d centre = mr > 1e-6 ? Eigen::Vector2d(m * ((mr + 0.1) / mr)) : m;
    support_odom = R * centre + tr;
    return Evidence::kOccupied;
  }
  if (occ == 0 && n_in >= 3 && through_in * 5 >= n_in * 4) return Evidence::kFree;
  return Evidence::kUnknown;
}

void PersonTracker::update(hal::Time t, const Eigen::Isometry3d& odom_T_base, const Detections& legs_base,
                           const Detections& torsos_base) {
  if (have_time_ && t < last_t_) {
    ++stale_updates_;
    return;
  }
  const double dt = have_time_ ? hal::to_seconds(t - last_t_) : 0.0;
  const hal::Time prev_t = last_t_;
  have_time_ = true;
  last_t_ = t;
  odom_T_base_ = odom_T_base;
  if (!torsos_base.empty()) torso_seen_ = true;

  transform_into(legs_base, odom_T_base, legs_odom_);
  transform_into(torsos_base, odom_T_base, torsos_odom_);

  last_dt_ = dt;
  for (Hyp& h : tracks_) {
    h.was_detected = h.detected;
    h.was_supported = h.ever_supported && h.last_supported == prev_t;
    predict(h, dt);
    h.detected = false;
    h.legs = 0;
    h.leg_sum_x = h.leg_sum_y = h.leg_cov = 0;
    h.track.torso_associated = false;
  }

  // ---- torsos: Hungarian, one per track ----
  const std::size_t nt = tracks_.size();
  const std::size_t nz = torsos_odom_.size();
  torso_used_.assign(nz, 0);
  const Eigen::Matrix2d torso_extra = Eigen::Matrix2d::Identity() * p_.torso_noise_sd_m * p_.torso_noise_sd_m;
  if (nt > 0 && nz > 0) {
    cost_.resize(static_cast<Eigen::Index>(nt), static_cast<Eigen::Index>(nz));
    for (std::size_t i = 0; i < nt; ++i)
      for (std::size_t j = 0; j < nz; ++j) {
        const double d2 = mahalanobis2(tracks_[i], torsos_odom_[j].position_m, torsos_odom_[j].covariance_m2 + torso_extra);
        cost_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = d2 <= p_.gate_chi2 ? d2 : kForbidden;
      }
    const std::vector<int>& a = hungarian_.solve(cost_);
    for (std::size_t i = 0; i < nt; ++i) {
      if (a[i] < 0) continue;
      const Detection& z = torsos_odom_[static_cast<std::size_t>(a[i])];
      correct(tracks_[i], z.position_m, z.covariance_m2 + torso_extra);
      tracks_[i].detected = true;
      tracks_[i].track.torso_associated = true;
      torso_used_[static_cast<std::size_t>(a[i])] = 1;
    }
  }

  // ---- legs: several per track, each to its nearest gated track ----
  const std::size_t nl = legs_odom_.size();
  leg_used_.assign(nl, 0);
  const double leg_extra = p_.leg_offset_sd_m * p_.leg_offset_sd_m;
  for (std::size_t j = 0; j < nl; ++j) {
    const Detection& z = legs_odom_[j];
    if (z.confidence < p_.min_leg_confidence) {
      leg_used_[j] = 2;  // ignored
      continue;
    }
    const Eigen::Matrix2d R = z.covariance_m2 + Eigen::Matrix2d::Identity() * leg_extra;
    double best = p_.gate_chi2;
    int best_i = -1;
    for (std::size_t i = 0; i < nt; ++i) {
      const double d2 = mahalanobis2(tracks_[i], z.position_m, R);
      if (d2 <= best) {
        best = d2;
        best_i = static_cast<int>(i);
      }
    }
    if (best_i < 0) continue;
    Hyp& h = tracks_[static_cast<std::size_t>(best_i)];
    // a two-leg segment is both legs at once: it weighs as two legs at its centre
    const int w = z.two_leg_segment ? 2 : 1;
    h.leg_sum_x += w * z.position_m.x();
    h.leg_sum_y += w * z.position_m.y();
    h.leg_cov += w * 0.5 * z.covariance_m2.trace();
    h.legs += w;
    leg_used_[j] = 1;
  }
  for (Hyp& h : tracks_) {
    h.track.legs_associated = h.legs;
    if (h.legs == 0) continue;
    const double k = h.legs;
    const Eigen::Vector2d mean(h.leg_sum_x / k, h.leg_sum_y / k);
    const double off = h.legs >= 2 ? p_.leg_pair_offset_sd_m : p_.leg_offset_sd_m;
    const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * (h.leg_cov / (k * k) + off * off);
    correct(h, mean, R);
    h.detected = true;
  }

  // ---- free-space / occupancy evidence at the undetected tracks ----
  // Only while tracks start from legs: with the torso laser the torso detections carry
  // standing people, and the evidence changed the two-laser demo for the worse (MOTA
  // 0.847 -> 0.757, docs/eval/tracking.md).
  const bool evidence = scan_ && p_.use_scan_evidence && seeding();
  for (Hyp& h : tracks_) {
    if (h.detected) {
      h.free_s = 0;
      continue;
    }
    if (!evidence) continue;
    Eigen::Vector2d support;
    switch (scan_evidence(h, support)) {
      case Evidence::kOccupied:
        h.free_s = 0;
        correct(h, support, Eigen::Matrix2d::Identity() * (p_.support_sd_m * p_.support_sd_m));
        h.last_supported = t;
        h.ever_supported = true;
        break;
      case Evidence::kFree:
        h.free_s += dt;
        break;
      case Evidence::kUnknown:
        break;
    }
  }
  scan_ = nullptr;

  // ---- detection rate bookkeeping ----
  for (Hyp& h : tracks_) {
    h.track.detection_rate =
        (1.0 - p_.detection_rate_alpha) * h.track.detection_rate + p_.detection_rate_alpha * (h.detected ? 1.0 : 0.0);
    if (h.detected) h.track.last_detected = t;
  }

  // ---- new tracks ----
  for (std::size_t j = 0; j < nz; ++j) {
    if (torso_used_[j]) continue;
    const Detection& z = torsos_odom_[j];
    if (!clear_of_tracks(z.position_m)) continue;
    create(z.position_m, z.covariance_m2 + torso_extra, t);
  }
  if (seeding()) update_seeds(t);

  prune(t);
}

void PersonTracker::update_seeds(hal::Time t) {
  // Group the unassociated legs: greedy nearest pairs within seed_pair_max_distance.
  const std::size_t nl = legs_odom_.size();
  std::vector<SeedObs>& obs = seed_obs_;
  obs.clear();
  std::vector<char>& grouped = grouped_;
  grouped.assign(nl, 0);
  for (std::size_t a = 0; a < nl; ++a) {
    if (leg_used_[a] || grouped[a]) continue;
    if (legs_odom_[a].two_leg_segment) {  // a whole person in one segment: a pair on its own
      grouped[a] = 1;
      obs.push_back({legs_odom_[a].position_m, legs_odom_[a].confidence, true});
      continue;
    }
    double best = p_.seed_pair_max_distance_m;
    std::size_t best_b = nl;
    for (std::size_t b = a + 1; b < nl; ++b) {
      if (leg_used_[b] || grouped[b] || legs_odom_[b].two_leg_segment) continue;
      const double d = (legs_odom_[a].position_m - legs_odom_[b].position_m).norm();
      if (d < best) {
        best = d;
        best_b = b;
      }
    }
    grouped[a] = 1;
    if (best_b < nl) {
      grouped[best_b] = 1;
      obs.push_back({0.5 * (legs_odom_[a].position_m + legs_odom_[best_b].position_m),
                     0.5 * (legs_odom_[a].confidence + legs_odom_[best_b].confidence), true});
    } else {
      obs.push_back({legs_odom_[a].position_m, legs_odom_[a].confidence, false});
    }
  }
  const double decay = p_.seed_evidence_tau_s > 0 ? std::exp(-last_dt_ / p_.seed_evidence_tau_s) : 0.0;
  for (Seed& s : seeds_) {
    s.hit = false;
    s.hit_pair = false;
    s.evidence *= decay;
  }
  for (const SeedObs& o : obs) {
    double best = std::numeric_limits<double>::infinity();
    Seed* bs = nullptr;
    for (Seed& s : seeds_) {
      if (s.hit) continue;
      // the gate grows with the time since the seed's last hit (a walking person)
      const double gate = std::min(p_.max_gate_m, p_.seed_gate_m + p_.seed_speed_m_s * hal::to_seconds(t - s.last_hit));
      const double d = (s.pos - o.pos).norm();
      if (d < gate && d < best) {
        best = d;
        bs = &s;
      }
    }
    if (!bs) {
      seeds_.emplace_back();
      bs = &seeds_.back();
    }
    bs->pos = o.pos;
    bs->hit = true;
    bs->conf_sum += o.conf;
    ++bs->conf_n;
    if (o.pair) ++bs->pair_hits;
    bs->hit_pair = o.pair;
    bs->evidence += o.conf * (o.pair ? 2.0 : 1.0);
    ++bs->total_hits;
    bs->last_hit = t;
  }
  // scans of the last seed_window_s (this one included), for the time-window rule
  std::copy_backward(scan_times_.begin(), scan_times_.end() - 1, scan_times_.end());
  scan_times_[0] = t;
  scan_times_n_ = std::min<int>(scan_times_n_ + 1, static_cast<int>(scan_times_.size()));
  int window_scans = 0;
  while (window_scans < scan_times_n_ && hal::to_seconds(t - scan_times_[static_cast<std::size_t>(window_scans)]) <
                                             p_.seed_window_s - 1e-6)
    ++window_scans;
  const std::uint32_t window = (p_.seed_window_scans >= 32) ? 0xffffffffu : ((1u << p_.seed_window_scans) - 1u);
  for (Seed& s : seeds_) {
    s.hits_mask = ((s.hits_mask << 1) | (s.hit ? 1u : 0u)) & window;
    s.recent_mask = (s.recent_mask << 1) | (s.hit ? 1u : 0u);
    s.recent_pair_mask = (s.recent_pair_mask << 1) | (s.hit_pair ? 1u : 0u);
    ++s.scans;
  }
  // Promote or drop.
  for (std::size_t i = 0; i < seeds_.size();) {
    Seed& s = seeds_[i];
    const int hits = std::popcount(s.hits_mask);
    const double conf = s.conf_n ? s.conf_sum / s.conf_n : 0.0;
    const bool ev_rule = p_.seed_min_evidence > 0;
    bool erase = (s.hits_mask == 0 && (!ev_rule || s.evidence < 0.1 * p_.seed_min_evidence)) || !clear_of_tracks(s.pos);
    const bool by_evidence = ev_rule && s.evidence >= p_.seed_min_evidence && s.total_hits >= p_.seed_min_hits;
    bool by_window = false;
    if (p_.seed_window_s > 0 && window_scans > 0) {
      const int k = std::min(window_scans, std::min(s.scans, 32));
      const std::uint32_t m = k >= 32 ? 0xffffffffu : ((1u << k) - 1u);
      const int recent = std::popcount(s.recent_mask & m);
      by_window = recent >= p_.seed_window_min_hits &&
                  std::popcount(s.recent_pair_mask & m) >= p_.seed_window_min_pair_hits &&
                  recent >= p_.seed_window_hit_fraction * static_cast<double>(window_scans) - 1e-9;
    }
    // a seed never seen as two legs needs seed_single_min_confidence (until
    // seed_single_strict_max_hits hits, if that is set)
    const bool lone_strict = s.pair_hits == 0 && (p_.seed_single_strict_max_hits <= 0 ||
                                                  s.total_hits < p_.seed_single_strict_max_hits);
    const double min_conf =
        lone_strict ? std::max(p_.seed_min_confidence, p_.seed_single_min_confidence) : p_.seed_min_confidence;
    if (!erase && conf >= min_conf &&
        ((hits >= p_.seed_pair_hits && s.pair_hits >= p_.seed_pair_hits) || hits >= p_.seed_single_hits || by_evidence ||
         by_window)) {
      const double sd = s.pair_hits >= p_.seed_pair_hits ? p_.leg_pair_offset_sd_m : p_.leg_offset_sd_m;
      create(s.pos, Eigen::Matrix2d::Identity() * (sd * sd + 0.01 * 0.01), t);
      erase = true;
    }
    if (erase) {
      seeds_[i] = seeds_.back();
      seeds_.pop_back();
    } else {
      ++i;
    }
  }
}

void PersonTracker::prune(hal::Time t) {
  for (std::size_t i = 0; i < tracks_.size();) {
    const Hyp& h = tracks_[i];
    const double age = hal::to_seconds(t - h.track.first_seen);
    const double coast = hal::to_seconds(t - h.track.last_detected);
    const bool verified = h.track.state == people::TrackState::kVerified;
    // largest eigenvalue of the 2x2 position covariance (closed form)
    const double a = h.P(0, 0), b = h.P(0, 1), c = h.P(1, 1);
    const double max_var = 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    // supported recently by scan points at the track's place (set_leg_scan())
    const bool supported = h.ever_supported && hal::to_seconds(t - h.last_supported) <= p_.max_coast_candidate_s;
    const double coast_limit = supported ? (verified ? p_.max_coast_supported_verified_s : p_.max_coast_supported_candidate_s)
                                         : (verified ? p_.max_coast_verified_s : p_.max_coast_candidate_s);
    const double min_rate = seeding() ? std::min(p_.min_detection_rate, p_.min_detection_rate_legs) : p_.min_detection_rate;
    bool remove = coast > std::max(coast_limit, verified ? p_.max_coast_verified_s : p_.max_coast_candidate_s);
    remove = remove || (!verified && !supported && age > p_.removal_grace_s && h.track.detection_rate < min_rate);
    remove = remove || (p_.free_space_remove_s > 0 && h.free_s >= p_.free_space_remove_s);
    remove = remove || max_var > p_.max_position_sd_m * p_.max_position_sd_m;
    if (remove) {
      tracks_.erase(tracks_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
  // Merge duplicates: keep the verified one, else the older one (smaller id).
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    for (std::size_t j = i + 1; j < tracks_.size();) {
      if ((tracks_[i].x.head<2>() - tracks_[j].x.head<2>()).norm() >= p_.merge_distance_m) {
        ++j;
        continue;
      }
      const bool vi = tracks_[i].track.state == people::TrackState::kVerified;
      const bool vj = tracks_[j].track.state == people::TrackState::kVerified;
      const bool keep_j = (vj && !vi) || (vj == vi && tracks_[j].track.id < tracks_[i].track.id);
      if (keep_j) std::swap(tracks_[i], tracks_[j]);
      // carry over the views/verifications of the dropped one
      tracks_[i].track.times_viewed = std::max(tracks_[i].track.times_viewed, tracks_[j].track.times_viewed);
      tracks_.erase(tracks_.begin() + static_cast<std::ptrdiff_t>(j));
    }
  }
}

void PersonTracker::fill(const Hyp& h, people::Track& out) const {
  out = h.track;
  out.stamp = last_t_;
  out.position_odom_m = h.x.head<2>();
  out.velocity_odom_m_s = h.x.tail<2>();
  out.covariance = h.P;
  const Eigen::Isometry3d base_T_odom = odom_T_base_.inverse();
  const Eigen::Matrix2d R = yaw_of(base_T_odom);
  out.position_base_m = R * out.position_odom_m + base_T_odom.translation().head<2>();
  out.velocity_base_m_s = R * out.velocity_odom_m_s;
  Eigen::Matrix4d B = Eigen::Matrix4d::Zero();
  B.topLeftCorner<2, 2>() = R;
  B.bottomRightCorner<2, 2>() = R;
  out.covariance_base = B * h.P * B.transpose();
}

void PersonTracker::tracks(people::Tracks& out) const {
  out.resize(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) fill(tracks_[i], out[i]);
}

people::Tracks PersonTracker::tracks() const {
  people::Tracks out;
  tracks(out);
  return out;
}

bool PersonTracker::on_verified(std::uint32_t id, hal::Time t, double face_height_m) {
  for (Hyp& h : tracks_) {
    if (h.track.id != id) continue;
    if (h.track.state != people::TrackState::kVerified) {
      h.track.state = people::TrackState::kVerified;
      h.track.verified_at = t;
    }
    ++h.track.verifications;
    if (face_height_m > 0) {
      h.track.face_height_m =
          h.track.face_height_m > 0 ? 0.7 * h.track.face_height_m + 0.3 * face_height_m : face_height_m;
    }
    return true;
  }
  return false;
}

bool PersonTracker::on_viewed(std::uint32_t id) {
  for (Hyp& h : tracks_) {
    if (h.track.id != id) continue;
    ++h.track.times_viewed;
    return true;
  }
  return false;
}

}  // namespace att::core::tracking
