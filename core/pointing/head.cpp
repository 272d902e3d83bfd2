#include "core/pointing/head.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace att::core::pointing {

namespace {
constexpr double kFaceWidthM = 0.16;        // nominal face width, for the cascade size window
constexpr int kCascadeFloorPx = 20;         // smallest face the cascades find (shared/data/README)
constexpr float kTopSearchRadiusM = 0.10f;  // horizontal radius for the head-top estimate
// Head top above the face centroid (the centroid lies about at the eyes; an adult head
// top is 0.10-0.14 m above them): a measurement outside this band saw something else
// (a raised arm, the neck of a false face) and is clamped into it.
constexpr float kMinTopOffsetM = 0.06f, kMaxTopOffsetM = 0.16f;
}  // namespace

HeadTracker::HeadTracker(HeadParams p, const std::string& frontal, const std::string& profile) : p_(p) {
  if (!frontal.empty() && !frontal_.load(frontal))
    throw std::runtime_error("cannot load face cascade '" + frontal + "'");
  if (!profile.empty() && !profile_.load(profile))
    throw std::runtime_error("cannot load face cascade '" + profile + "'");
  faces_.reserve(32);
}

void HeadTracker::reset() {
  state_ = HeadState{};
  lost_frames_ = 0;
  search_skip_ = 0;
  searches_ = 0;
}

void HeadTracker::seed(const Eigen::Vector3f& c) {
  state_ = HeadState{};
  state_.valid = true;
  state_.centroid = c;
  lost_frames_ = 0;
}

bool HeadTracker::plausible_height(const Eigen::Vector3f& c, const Eigen::Vector3f& up) const {
  if (!cam_height_m_) return true;
  const float z = *cam_height_m_ + c.dot(up);
  return z >= p_.min_face_height_m && z <= p_.max_face_height_m;
}

bool HeadTracker::centroid_from_box(const Cloud& c, const cv::Rect& box, Eigen::Vector3f& out, int& n) const {
  const int u0 = std::max(0, box.x), v0 = std::max(0, box.y);
  const int u1 = std::min(c.width, box.x + box.width), v1 = std::min(c.height, box.y + box.height);
  // Start from the median depth (robust to background filling part of the box), then
  // the paper's centroid / reject far points / recompute, twice.
  // The median depth of the box's central half: the detector centres the box on the face.
  std::vector<float> zs;
  zs.reserve(static_cast<std::size_t>(std::max(0, (u1 - u0) * (v1 - v0))));
  const int qu = (u1 - u0) / 4, qv = (v1 - v0) / 4;
  for (int v = v0 + qv; v < v1 - qv; ++v)
    for (int u = u0 + qu; u < u1 - qu; ++u)
      if (c.ok(u, v)) zs.push_back(c.at(u, v).z());
  if (zs.size() < 3) return false;
  n = 0;
  std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(zs.size() / 2), zs.end());
  const float zmed = zs[zs.size() / 2];
  Eigen::Vector3f m = Eigen::Vector3f::Zero();
  int k = 0;
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u)
      if (c.ok(u, v) && std::abs(c.at(u, v).z() - zmed) < p_.outlier_distance_m) {
        m += c.at(u, v);
        ++k;
      }
  if (k < p_.min_points) return false;
  m /= static_cast<float>(k);
  const float r2 = static_cast<float>(p_.outlier_distance_m * p_.outlier_distance_m);
  for (int it = 0; it < 2; ++it) {
    Eigen::Vector3f s = Eigen::Vector3f::Zero();
    k = 0;
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u)
        if (c.ok(u, v) && (c.at(u, v) - m).squaredNorm() < r2) {
          s += c.at(u, v);
          ++k;
        }
    if (k < p_.min_points) return false;
    m = s / static_cast<float>(k);
  }
  out = m;
  n = k;
  return true;
}

bool HeadTracker::detect(const hal::TofFrame& f, const Cloud& c, const Eigen::Vector3f& up, bool far_scale,
                         const std::optional<Eigen::Vector3f>& prefer) {
  ++detector_runs_;
  const int w = f.intrinsics.width, h = f.intrinsics.height;
  if (w <= 0 || h <= 0 || f.amplitude.size() < static_cast<std::size_t>(w) * h) return false;
  // Normalise the amplitude to 8 bit by a high percentile (amplitude falls with r^2).
  float hi = 0;
  {
    std::vector<float>& tmp = scratch_;
    tmp.clear();
    for (std::size_t i = 0; i < f.amplitude.size(); i += 3) tmp.push_back(f.amplitude[i]);
    const std::size_t k = tmp.size() * 99 / 100;
    std::nth_element(tmp.begin(), tmp.begin() + static_cast<std::ptrdiff_t>(k), tmp.end());
    hi = tmp[k];
  }
  if (!(hi > 0)) hi = f.amplitude_max > 0 ? f.amplitude_max : 1.f;
  amp8_.create(h, w, CV_8UC1);
  const float s = 255.f / hi;
  for (int v = 0; v < h; ++v) {
    auto* row = amp8_.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u)
      row[u] = static_cast<std::uint8_t>(std::clamp(f.amplitude[static_cast<std::size_t>(v) * w + u] * s, 0.f, 255.f));
  }
  double sc = std::max(1.0, p_.upsample);
  if (p_.min_face_px_at_max_range > 0 && f.intrinsics.fx > 0)
    sc = std::max(sc, std::min(4.0, p_.min_face_px_at_max_range * p_.max_range_m / (f.intrinsics.fx * kFaceWidthM)));
  if (far_scale && p_.far_face_px_at_max_range > 0 && f.intrinsics.fx > 0)
    sc = std::max(sc, std::min(4.0, p_.far_face_px_at_max_range * p_.max_range_m / (f.intrinsics.fx * kFaceWidthM)));
  last_scale_ = sc;
  cv::resize(amp8_, up8_, cv::Size(), sc, sc, cv::INTER_LINEAR);
  const double fx = f.intrinsics.fx;
  const int min_px = std::max(kCascadeFloorPx, static_cast<int>(fx * kFaceWidthM / p_.max_range_m * sc * 0.7));
  const int max_px = std::max(min_px + 1, static_cast<int>(fx * kFaceWidthM / p_.min_range_m * sc * 1.5));
  faces_.clear();
  std::vector<cv::Rect> found;
  auto run = [&](cv::CascadeClassifier& cc, bool mirrored) {
    if (cc.empty()) return;
    found.clear();
    cc.detectMultiScale(mirrored ? flipped_ : up8_, found, p_.cascade_scale_factor, p_.cascade_min_neighbours, 0,
                        cv::Size(min_px, min_px), cv::Size(max_px, max_px));
    for (cv::Rect r : found) {
      if (mirrored) r.x = up8_.cols - r.x - r.width;
      faces_.push_back(cv::Rect(static_cast<int>(r.x / sc), static_cast<int>(r.y / sc),
                                std::max(1, static_cast<int>(r.width / sc)), std::max(1, static_cast<int>(r.height / sc))));
    }
  };
  run(frontal_, false);
  if (p_.use_profile && !profile_.empty()) {
    run(profile_, false);
    cv::flip(up8_, flipped_, 1);
    run(profile_, true);
  }
  bool any = false;
  float best_score = 0;
  HeadState best;
  for (const cv::Rect& r : faces_) {
    Eigen::Vector3f m;
    int n = 0;
    if (!centroid_from_box(c, r, m, n)) continue;
    const double z = m.z();
    if (z < p_.min_range_m || z > p_.max_range_m) continue;
    const double width_m = r.width * z / fx;
    if (width_m < p_.face_width_min_m || width_m > p_.face_width_max_m) continue;
    if (!plausible_height(m, up)) continue;
    const float score = prefer ? (m - *prefer).norm() : m.norm();
    if (!any || score < best_score) {
      any = true;
      best_score = score;
      best.centroid = m;
      best.face_box = r;
      best.points = n;
    }
  }
  if (!any) return false;
  state_ = best;
  state_.valid = true;
  state_.from_face = true;
  state_.frames_tracked = 0;
  return true;
}

bool HeadTracker::track(const Cloud& c, const hal::Intrinsics& intr, const Eigen::Vector3f& up) {
  Eigen::Vector3f centre = state_.centroid;
  const Eigen::Vector3f start = centre;
  const float r2 = static_cast<float>(p_.track_radius_m * p_.track_radius_m);
  const float top_r2 = kTopSearchRadiusM * kTopSearchRadiusM;
  int n = 0;
  for (int it = 0; it < p_.track_iterations; ++it) {
    if (centre.z() <= 0.1f) return false;
    const int pu = static_cast<int>(std::lround(intr.fx * centre.x() / centre.z() + intr.cx));
    const int pv = static_cast<int>(std::lround(intr.fy * centre.y() / centre.z() + intr.cy));
    const int win = static_cast<int>(std::ceil((p_.track_radius_m + 0.05) * intr.fx / centre.z())) + 1;
    Eigen::Vector3f s = Eigen::Vector3f::Zero();
    float top = -1e9f;
    n = 0;
    for (int v = std::max(0, pv - win); v <= std::min(c.height - 1, pv + win); ++v)
      for (int u = std::max(0, pu - win); u <= std::min(c.width - 1, pu + win); ++u) {
        if (!c.ok(u, v)) continue;
        const Eigen::Vector3f& p = c.at(u, v);
        const Eigen::Vector3f d = p - centre;
        const float dn2 = d.squaredNorm();
        if (dn2 < r2) {
          s += p;
          ++n;
        }
        const float du = d.dot(up);
        if (dn2 - du * du < top_r2 && du > -0.1f && du < 0.35f) top = std::max(top, p.dot(up));
      }
    if (n < p_.min_points) return false;
    Eigen::Vector3f m = s / static_cast<float>(n);
    if (top > -1e8f) m += ((top - top_offset_m_) - m.dot(up)) * up;  // vertical anchor: the head top
    centre = m;
  }
  if ((centre - start).norm() > p_.track_max_jump_m || !plausible_height(centre, up)) return false;
  state_.centroid = centre;
  state_.points = n;
  state_.from_face = false;
  state_.face_box = cv::Rect();
  ++state_.frames_tracked;
  return true;
}

const HeadState& HeadTracker::update(const hal::TofFrame& f, const Cloud& c, const Eigen::Vector3f& up,
                                     const std::optional<Eigen::Vector3f>& prefer) {
  if (state_.valid) {
    if (track(c, f.intrinsics, up)) {
      lost_frames_ = 0;
      state_.stale = false;
      return state_;
    }
    ++lost_frames_;
  }
  const bool search_now = state_.valid || p_.search_every_frames <= 1 || search_skip_ <= 0;
  if (!state_.valid && search_now) search_skip_ = p_.search_every_frames - 1;
  else if (!state_.valid) --search_skip_;
  // Every other search without a tracked head at the far scale (HeadParams::far_face_px_at_max_range).
  const bool far = search_now && !state_.valid && (searches_++ % 2) == 1;
  if (has_cascades() && search_now && detect(f, c, up, far, prefer)) {
    lost_frames_ = 0;
    searches_ = 0;
    // Measure where the head top is relative to the face centroid, for tracking.
    const Eigen::Vector3f m = state_.centroid;
    float top = m.dot(up);
    const float top_r2 = kTopSearchRadiusM * kTopSearchRadiusM;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      if (!c.valid[i]) continue;
      const Eigen::Vector3f d = c.points[i] - m;
      const float du = d.dot(up);
      if (du > -0.05f && du < 0.35f && d.squaredNorm() - du * du < top_r2) top = std::max(top, c.points[i].dot(up));
    }
    top_offset_m_ = std::clamp(top - m.dot(up), kMinTopOffsetM, kMaxTopOffsetM);
    return state_;
  }
  // Neither tracked nor detected: keep the last head for a few frames (stale), then drop it.
  if (state_.valid && lost_frames_ <= p_.max_lost_frames) {
    state_.stale = true;
    return state_;
  }
  state_ = HeadState{};
  return state_;
}

}  // namespace att::core::pointing
