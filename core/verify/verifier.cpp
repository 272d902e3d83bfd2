#include "core/verify/verifier.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <stdexcept>

namespace att::core::verify {

const char* to_string(Verification::Cue c) {
  switch (c) {
    case Verification::Cue::kFrontalFace: return "frontal_face";
    case Verification::Cue::kProfileFace: return "profile_face";
    case Verification::Cue::kUpperBody: return "upper_body";
  }
  return "?";
}

namespace {

struct Camera {
  Eigen::Isometry3d base_T_opt;
  Eigen::Isometry3d opt_T_base;
  hal::Intrinsics K;
  Eigen::Vector3d centre;  // camera centre in base
  // pixel of a base-frame point; false if behind the camera
  bool project(const Eigen::Vector3d& p_base, Eigen::Vector2d& uv, double& depth) const {
    const Eigen::Vector3d p = opt_T_base * p_base;
    depth = p.z();
    if (p.z() < 0.05) return false;
    uv = {K.fx * p.x() / p.z() + K.cx, K.fy * p.y() / p.z() + K.cy};
    return true;
  }
  // viewing ray through a pixel, in base
  Eigen::Vector3d ray(double u, double v) const {
    const Eigen::Vector3d d_opt((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
    return (base_T_opt.linear() * d_opt).normalized();
  }
};

double iou(const cv::Rect& a, const cv::Rect& b) {
  const double i = (a & b).area();
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0.0;
}

}  // namespace

std::optional<cv::Rect> project_patch(const Eigen::Vector2d& track, const Eigen::Isometry3d& base_T_optical,
                                      const hal::Intrinsics& K, double width_m, double bottom_m, double height_m) {
  Camera cam{base_T_optical, base_T_optical.inverse(), K, base_T_optical.translation()};
  Eigen::Vector2d los = track - cam.centre.head<2>();
  if (los.norm() < 1e-6) return std::nullopt;
  los.normalize();
  const Eigen::Vector2d ortho(-los.y(), los.x());
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sz = 0; sz <= 1; ++sz) {
      const Eigen::Vector2d xy = track + ortho * (0.5 * width_m * sx);
      const Eigen::Vector3d p(xy.x(), xy.y(), bottom_m + sz * height_m);
      Eigen::Vector2d uv;
      double depth;
      if (!cam.project(p, uv, depth)) return std::nullopt;
      umin = std::min(umin, uv.x());
      umax = std::max(umax, uv.x());
      vmin = std::min(vmin, uv.y());
      vmax = std::max(vmax, uv.y());
    }
  const int x0 = std::max(0, static_cast<int>(std::floor(umin)));
  const int y0 = std::max(0, static_cast<int>(std::floor(vmin)));
  const int x1 = std::min(K.width, static_cast<int>(std::ceil(umax)));
  const int y1 = std::min(K.height, static_cast<int>(std::ceil(vmax)));
  if (x1 - x0 < 8 || y1 - y0 < 8) return std::nullopt;
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

struct Verifier::Impl {
  cv::CascadeClassifier frontal, profile, upper;
  cv::HOGDescriptor hog;
  bool has_profile = false, has_upper = false, use_hog = false;
  cv::Mat grey, roi_grey, scaled, flipped;
  std::vector<cv::Rect> found;
  struct Face {
    cv::Rect box;
    Verification::Cue cue;
  };
  std::vector<Face> faces;
};

Verifier::Verifier(VerifierParams params) : impl_(std::make_unique<Impl>()), p_(std::move(params)) {
  if (!impl_->frontal.load(p_.frontal_cascade))
    throw std::runtime_error("verifier: cannot load frontal face cascade '" + p_.frontal_cascade + "'");
  if (!p_.profile_cascade.empty()) {
    if (!impl_->profile.load(p_.profile_cascade))
      throw std::runtime_error("verifier: cannot load profile face cascade '" + p_.profile_cascade + "'");
    impl_->has_profile = true;
  }
  if (p_.upper_body_detector == "haar") {
    if (!impl_->upper.load(p_.upper_body_cascade))
      throw std::runtime_error("verifier: cannot load upper-body cascade '" + p_.upper_body_cascade + "'");
    impl_->has_upper = true;
  } else if (p_.upper_body_detector == "hog") {
    impl_->hog.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
    impl_->use_hog = true;
  } else if (p_.upper_body_detector != "none") {
    throw std::runtime_error("verifier: upper_body_detector must be haar, hog or none, not '" +
                             p_.upper_body_detector + "'");
  }
  if (p_.face_search != "patches" && p_.face_search != "frame")
    throw std::runtime_error("verifier: face_search must be patches or frame, not '" + p_.face_search + "'");
}

Verifier::~Verifier() = default;
Verifier::Verifier(Verifier&&) noexcept = default;
Verifier& Verifier::operator=(Verifier&&) noexcept = default;

std::vector<Verification> Verifier::process(const hal::ColourImage& image, const Eigen::Isometry3d& base_T_optical,
                                            const people::Tracks& tracks) {
  std::vector<Verification> out;
  process(image, base_T_optical, tracks, out);
  return out;
}

void Verifier::process(const hal::ColourImage& image, const Eigen::Isometry3d& base_T_optical,
                       const people::Tracks& tracks, std::vector<Verification>& out) {
  out.clear();
  stats_ = {};
  Impl& m = *impl_;
  const hal::Intrinsics& K = image.intrinsics;
  if (K.width <= 0 || K.height <= 0 || image.bgr.size() < static_cast<std::size_t>(K.width) * K.height * 3) return;
  const cv::Mat bgr(K.height, K.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
  const Camera cam{base_T_optical, base_T_optical.inverse(), K, base_T_optical.translation()};
  m.faces.clear();

  // Detect faces in a grey region (offset into the image), upsampling small faces.
  auto detect_faces = [&](const cv::Rect& r, double min_px, double max_px) {
    cv::cvtColor(bgr(r), m.roi_grey, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(m.roi_grey, m.roi_grey);
    // Scale the region so that the smallest acceptable face is just the cascade's window:
    // upsample small faces (far tracks), downsample large ones (the finest pyramid level
    // dominates the cascade's cost).
    double s = std::min(p_.max_upsample, p_.min_cascade_face_px / std::max(1.0, min_px));
    if (max_px <= 0) s = 1.0;  // whole-frame search: as is
    const cv::Mat* g = &m.roi_grey;
    if (std::abs(s - 1.0) > 0.05) {
      cv::resize(m.roi_grey, m.scaled, cv::Size(), s, s, s > 1.0 ? cv::INTER_LINEAR : cv::INTER_AREA);
      g = &m.scaled;
    } else {
      s = 1.0;
    }
    const int mn = std::max(1, static_cast<int>(min_px * s));
    const cv::Size min_size(mn, mn);
    const cv::Size max_size = max_px > 0 ? cv::Size(static_cast<int>(max_px * s) + 1, static_cast<int>(max_px * s) + 1)
                                         : cv::Size();
    auto add = [&](const cv::Rect& f, Verification::Cue cue, bool mirrored) {
      cv::Rect2d d(f.x, f.y, f.width, f.height);
      if (mirrored) d.x = g->cols - f.x - f.width;
      const cv::Rect box(r.x + static_cast<int>(std::lround(d.x / s)), r.y + static_cast<int>(std::lround(d.y / s)),
                         static_cast<int>(std::lround(d.width / s)), static_cast<int>(std::lround(d.height / s)));
      // one face, several detections (frontal + profile, overlapping regions)
      const cv::Point c(box.x + box.width / 2, box.y + box.height / 2);
      for (const auto& e : m.faces)
        if (iou(e.box, box) > 0.3 || e.box.contains(c) || box.contains({e.box.x + e.box.width / 2, e.box.y + e.box.height / 2}))
          return;
      m.faces.push_back({box, cue});
    };
    m.found.clear();
    m.frontal.detectMultiScale(*g, m.found, p_.scale_factor, p_.min_neighbors, 0, min_size, max_size);
    for (const auto& f : m.found) add(f, Verification::Cue::kFrontalFace, false);
    if (m.has_profile && !(p_.profile_only_without_frontal && !m.found.empty())) {
      m.found.clear();
      m.profile.detectMultiScale(*g, m.found, p_.scale_factor, p_.min_neighbors, 0, min_size, max_size);
      for (const auto& f : m.found) add(f, Verification::Cue::kProfileFace, false);
      cv::flip(*g, m.flipped, 1);
      m.found.clear();
      m.profile.detectMultiScale(m.flipped, m.found, p_.scale_factor, p_.min_neighbors, 0, min_size, max_size);
      for (const auto& f : m.found) add(f, Verification::Cue::kProfileFace, true);
    }
  };

  auto usable = [&](const people::Track& t) {
    const double r = (t.position_base_m - cam.centre.head<2>()).norm();
    return r >= p_.min_range_m && r <= p_.max_range_m;
  };
  auto depth_of = [&](const people::Track& t, double z) {
    Eigen::Vector2d uv;
    double d = 0;
    if (!cam.project(Eigen::Vector3d(t.position_base_m.x(), t.position_base_m.y(), z), uv, d)) return -1.0;
    return d;
  };

  // ---- faces ----
  if (p_.face_search == "frame") {
    detect_faces(cv::Rect(0, 0, K.width, K.height), p_.min_cascade_face_px, 0);
  } else {
    for (const auto& t : tracks) {
      if (!usable(t)) continue;
      const auto patch = project_patch(t.position_base_m, base_T_optical, K, p_.patch_width_m, p_.patch_bottom_m,
                                       p_.patch_height_m);
      if (!patch) continue;
      ++stats_.regions;
      const double d = depth_of(t, p_.patch_bottom_m + 0.5 * p_.patch_height_m);
      if (d <= 0) continue;
      const double head_px = K.fx * p_.head_width_m / d;
      // search a little beyond the accepted ratios: box sizes jitter between pyramid levels
      detect_faces(*patch, 0.8 * head_px * p_.face_ratio_min, 1.25 * head_px * p_.face_ratio_max);
    }
  }
  stats_.faces = static_cast<int>(m.faces.size());

  for (const auto& f : m.faces) {
    const double fu = f.box.x + 0.5 * f.box.width, fv = f.box.y + 0.5 * f.box.height;
    const Eigen::Vector3d d = cam.ray(fu, fv);
    const Eigen::Vector2d dxy = d.head<2>();
    if (dxy.norm() < 1e-6) continue;
    // track closest to the line of sight (horizontal plane), in front of the camera
    const people::Track* best = nullptr;
    double best_dist = p_.max_line_of_sight_m, best_s = 0;
    for (const auto& t : tracks) {
      if (!usable(t)) continue;
      const Eigen::Vector2d rel = t.position_base_m - cam.centre.head<2>();
      const double s = rel.dot(dxy) / dxy.squaredNorm();
      if (s <= 0) continue;
      const double dist = (rel - s * dxy).norm();
      if (dist < best_dist) {
        best_dist = dist;
        best = &t;
        best_s = s;
      }
    }
    if (!best) {
      ++stats_.faces_unmatched;
      continue;
    }
    const double face_z = cam.centre.z() + best_s * d.z();
    Eigen::Vector2d uv;
    double depth = 0;
    if (!cam.project(Eigen::Vector3d(best->position_base_m.x(), best->position_base_m.y(), face_z), uv, depth)) {
      ++stats_.faces_unmatched;
      continue;
    }
    // check 1: track projection horizontally within a multiple of the face box
    if (std::abs(uv.x() - fu) > 0.5 * p_.face_box_multiple * f.box.width) {
      ++stats_.faces_rejected_position;
      continue;
    }
    // check 2: box width vs a standard head at the track's depth
    const double expected_px = K.fx * p_.head_width_m / depth;
    const double ratio = f.box.width / expected_px;
    if (ratio < p_.face_ratio_min || ratio > p_.face_ratio_max) {
      ++stats_.faces_rejected_scale;
      continue;
    }
    // at most one face verification per track and frame
    bool dup = false;
    for (const auto& o : out) dup = dup || o.track_id == best->id;
    if (!dup) out.push_back({best->id, f.cue, f.box, face_z, ratio});
  }

  // ---- upper bodies, only on the track's patch ----
  if (!m.has_upper && !m.use_hog) return;
  for (const auto& t : tracks) {
    if (!usable(t)) continue;
    const double bottom = m.use_hog ? 0.0 : p_.patch_bottom_m;
    const double height = m.use_hog ? p_.patch_bottom_m + p_.patch_height_m : p_.patch_height_m;
    const auto patch = project_patch(t.position_base_m, base_T_optical, K, p_.patch_width_m, bottom, height);
    if (!patch) continue;
    Eigen::Vector2d uv;
    double depth = 0;
    if (!cam.project(Eigen::Vector3d(t.position_base_m.x(), t.position_base_m.y(), p_.patch_bottom_m + 0.5 * p_.patch_height_m),
                     uv, depth))
      continue;
    const double expected_px = K.fx * p_.upper_body_width_m / depth;
    cv::cvtColor(bgr(*patch), m.roi_grey, cv::COLOR_BGR2GRAY);
    m.found.clear();
    double s = 1.0;
    if (m.use_hog) {
      // the default people model sees a ~96 px tall person in a 64x128 window
      const double person_px = K.fy * (p_.patch_bottom_m + p_.patch_height_m) / depth;
      s = std::clamp(110.0 / std::max(1.0, person_px), 0.2, p_.max_upsample);
      cv::resize(m.roi_grey, m.scaled, cv::Size(), s, s, cv::INTER_LINEAR);
      if (m.scaled.cols < 64 || m.scaled.rows < 128) {
        cv::copyMakeBorder(m.scaled, m.scaled, 0, std::max(0, 128 - m.scaled.rows), 0, std::max(0, 64 - m.scaled.cols),
                           cv::BORDER_REPLICATE);
      }
      std::vector<double> weights;
      m.hog.detectMultiScale(m.scaled, m.found, weights, p_.hog_hit_threshold, cv::Size(8, 8), cv::Size(), 1.1, 2.0);
    } else {
      cv::equalizeHist(m.roi_grey, m.roi_grey);
      const double min_px = expected_px * p_.upper_body_ratio_min;
      if (min_px < 22) s = std::min(p_.max_upsample, 22.0 / std::max(1.0, min_px));
      const cv::Mat* g = &m.roi_grey;
      if (s > 1.0) {
        cv::resize(m.roi_grey, m.scaled, cv::Size(), s, s, cv::INTER_LINEAR);
        g = &m.scaled;
      }
      const int mn = std::max(22, static_cast<int>(min_px * s));
      const int mx = static_cast<int>(expected_px * p_.upper_body_ratio_max * s) + 1;
      m.upper.detectMultiScale(*g, m.found, p_.scale_factor, p_.min_neighbors, 0, cv::Size(mn, mn * 18 / 22),
                               cv::Size(mx, mx));
    }
    for (const auto& f : m.found) {
      const cv::Rect box(patch->x + static_cast<int>(f.x / s), patch->y + static_cast<int>(f.y / s),
                         static_cast<int>(f.width / s), static_cast<int>(f.height / s));
      const double cx = box.x + 0.5 * box.width;
      if (std::abs(cx - uv.x()) > 0.5 * box.width) continue;  // not centred on the track
      const double ratio = box.width / expected_px;
      if (!m.use_hog && (ratio < p_.upper_body_ratio_min || ratio > p_.upper_body_ratio_max)) continue;
      ++stats_.upper_bodies;
      out.push_back({t.id, Verification::Cue::kUpperBody, box, 0.0, ratio});
      break;
    }
  }
}

}  // namespace att::core::verify
