#include "core/verify/verifier.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <stdexcept>
#include <unordered_map>

namespace att::core::verify {

const char* to_string(Verification::Cue c) {
  switch (c) {
    case Verification::Cue::kFrontalFace: return "frontal_face";
    case Verification::Cue::kProfileFace: return "profile_face";
    case Verification::Cue::kUpperBody: return "upper_body";
  }
  return "?";
}

VerifierParams VerifierParams::exhaustive() {
  VerifierParams p;
  p.frontal_cascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
  p.profile_cascade = "/usr/share/opencv4/haarcascades/haarcascade_profileface.xml";
  p.min_neighbors = 3;
  p.split_passes = false;
  p.alternate_scale_phase = false;
  p.profile_only_without_frontal = true;
  p.face_search_ratio_min = 0.7;
  p.face_search_ratio_max = 1.45;
  p.patch_scale_factor = 1.1;
  p.patch_face_px = 32;
  p.profile_face_px = 32;
  p.profile_scale_factor = 1.1;
  p.profile_min_neighbors = 3;
  p.profile_search_ratio_min = 0.7;
  p.profile_search_ratio_max = 1.6;
  return p;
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

std::optional<cv::Rect> face_band(const Eigen::Vector2d& track, double face_height_m,
                                  const Eigen::Isometry3d& base_T_optical, const hal::Intrinsics& K,
                                  const VerifierParams& p, double max_box_ratio, int half) {
  // Largest box searched, in metres. Check 1 accepts a face whose centre lies within
  // face_box_multiple/2 box widths of the track, so no face outside this band can pass.
  if (max_box_ratio <= 0) max_box_ratio = std::max(p.face_search_ratio_max, p.profile_search_ratio_max);
  const double box_m = max_box_ratio * p.head_width_m;
  const double half_w = std::min(0.5 * p.patch_width_m, (0.5 * p.face_box_multiple + 0.5) * box_m);
  double z0 = p.face_z_min_m, z1 = p.face_z_max_m;
  if (face_height_m > 0) {
    z0 = std::max(z0, face_height_m - p.face_z_known_tol_m);
    z1 = std::min(z1, face_height_m + p.face_z_known_tol_m);
    if (z1 <= z0) z0 = z1 = std::clamp(face_height_m, p.face_z_min_m, p.face_z_max_m);
  } else if (half == 0 || half == 1) {
    (half == 0 ? z1 : z0) = 0.5 * (p.face_z_min_m + p.face_z_max_m);
  }
  z0 -= 0.5 * box_m;
  z1 += 0.5 * box_m;
  return project_patch(track, base_T_optical, K, 2.0 * half_w, z0, z1 - z0);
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
  struct Memory {
    hal::Time verified{};      // last frame in which this Verifier verified the track
    hal::Time searched{};      // last frame in which it was searched
    bool ever_verified = false;
    bool ever_searched = false;
    int pass_cycle = 0;        // split_passes: position in the track's pass sequence
    unsigned frontal_passes = 0, profile_passes = 0;  // passes over the track so far (split_passes)
  };
  std::unordered_map<std::uint32_t, Memory> memory, next_memory;
  struct Candidate {
    const people::Track* track;
    int rank;                  // 0 never verified, 1 verified before
    hal::Time searched;
    bool ever_searched;
  };
  std::vector<Candidate> candidates;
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
  const hal::Time stamp = image.header.stamp;

  // Face search in a grey region r (image pixels) with box widths in [min_px, max_px]
  // (max_px <= 0: whole-frame search, any size from the cascade's window up). For each
  // pass the region is rescaled so that min_px becomes that pass's smallest face
  // (patch_face_px frontal, profile_face_px profile, at least the cascade's window):
  // small faces are upsampled (up to max_upsample), large ones downsampled, so the
  // cascade runs only the few pyramid levels between min and max. `passes`: bit 0
  // frontal, bit 1 profile, bit 2 mirrored profile. Returns the raw frontal detections.
  auto detect_faces = [&](const cv::Rect& r, double min_px, double max_px, double profile_min_px, double profile_max_px,
                          unsigned passes, double phase) {
    cv::cvtColor(bgr(r), m.roi_grey, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(m.roi_grey, m.roi_grey);
    const bool frame = max_px <= 0;
    // one pass: cascade cc on the region rescaled for a smallest face of face_px, mirrored or not
    auto run = [&](cv::CascadeClassifier& cc, double face_px, double min_face_px, double max_face_px, double step,
                   int neighbours, bool mirrored, Verification::Cue cue) {
      const cv::Size w = cc.getOriginalWindowSize();
      double s = 1.0;
      if (!frame) s = std::min(p_.max_upsample, phase * std::max<double>(w.width, face_px) / std::max(1.0, min_face_px));
      const cv::Mat* g = &m.roi_grey;
      if (std::abs(s - 1.0) > 0.02) {
        cv::resize(m.roi_grey, m.scaled, cv::Size(), s, s, s > 1.0 ? cv::INTER_LINEAR : cv::INTER_AREA);
        g = &m.scaled;
      } else {
        s = 1.0;
      }
      if (mirrored) {
        cv::flip(*g, m.flipped, 1);
        g = &m.flipped;
      }
      // min/max sizes are box widths; a cascade with a non-square window (LBP profile:
      // 20x34) gets the heights its window has at those widths
      const double aspect = w.width > 0 ? static_cast<double>(w.height) / w.width : 1.0;
      const int mn = std::max(1, static_cast<int>(std::floor(min_face_px * s)));
      const cv::Size min_size(mn, static_cast<int>(std::ceil(mn * aspect)));
      cv::Size max_size;
      if (max_face_px > 0) {
        const int mx = static_cast<int>(max_face_px * s) + 1;
        max_size = cv::Size(mx, static_cast<int>(std::ceil(mx * aspect)));
      }
      m.found.clear();
      ++stats_.cascade_passes;
      stats_.search_pixels += static_cast<long>(g->total());
      cc.detectMultiScale(*g, m.found, step, neighbours, 0, min_size, max_size);
      for (const auto& f : m.found) {
        cv::Rect2d d(f.x, f.y, f.width, f.height);
        if (mirrored) d.x = g->cols - f.x - f.width;
        const cv::Rect box(r.x + static_cast<int>(std::lround(d.x / s)), r.y + static_cast<int>(std::lround(d.y / s)),
                           static_cast<int>(std::lround(d.width / s)), static_cast<int>(std::lround(d.height / s)));
        // one face, several detections (frontal + profile, overlapping regions)
        const cv::Point c(box.x + box.width / 2, box.y + box.height / 2);
        bool dup = false;
        for (const auto& e : m.faces)
          dup = dup || iou(e.box, box) > 0.3 || e.box.contains(c) ||
                box.contains({e.box.x + e.box.width / 2, e.box.y + e.box.height / 2});
        if (!dup) m.faces.push_back({box, cue});
      }
      return m.found.size();
    };
    const double step = frame ? p_.scale_factor : p_.patch_scale_factor;
    const double profile_step = frame ? p_.scale_factor : p_.profile_scale_factor;
    std::size_t frontal = 0;
    if (passes & 1u)
      frontal = run(m.frontal, p_.patch_face_px, min_px, max_px, step, p_.min_neighbors, false,
                    Verification::Cue::kFrontalFace);
    if (!m.has_profile || (p_.profile_only_without_frontal && frontal > 0)) return frontal;
    for (const bool mirrored : {false, true})
      if (passes & (mirrored ? 4u : 2u))
        run(m.profile, p_.profile_face_px, frame ? min_px : profile_min_px, profile_max_px, profile_step,
            p_.profile_min_neighbors, mirrored, Verification::Cue::kProfileFace);
    return frontal;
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

  // ---- which tracks are searched this frame ----
  // Memory is kept for the tracks of this frame only (ids of dropped tracks are forgotten).
  m.next_memory.clear();
  m.candidates.clear();
  const bool patches = p_.face_search == "patches";
  for (const auto& t : tracks) {
    Impl::Memory mem;
    if (auto it = m.memory.find(t.id); it != m.memory.end()) mem = it->second;
    m.next_memory[t.id] = mem;
    if (!usable(t)) continue;
    if (p_.reverify_interval_s > 0 && mem.ever_verified && stamp >= mem.verified &&
        std::chrono::duration<double>(stamp - mem.verified).count() < p_.reverify_interval_s) {
      ++stats_.skipped_recent;
      continue;
    }
    m.candidates.push_back({&t, mem.ever_verified ? 1 : 0, mem.searched, mem.ever_searched});
  }
  // Never searched first (never verified before verified), then least recently searched
  // (round robin; verified tracks wait reverify_interval_s between searches anyway, so
  // unverified ones get nearly all the searches without starving the verified ones).
  std::stable_sort(m.candidates.begin(), m.candidates.end(), [](const Impl::Candidate& a, const Impl::Candidate& b) {
    if (a.ever_searched != b.ever_searched) return !a.ever_searched;
    if (a.searched != b.searched) return a.searched < b.searched;
    return a.rank < b.rank;
  });
  if (p_.max_tracks_per_frame > 0 && static_cast<int>(m.candidates.size()) > p_.max_tracks_per_frame) {
    stats_.deferred = static_cast<int>(m.candidates.size()) - p_.max_tracks_per_frame;
    m.candidates.resize(static_cast<std::size_t>(p_.max_tracks_per_frame));
  }
  for (const auto& c : m.candidates) {
    auto& mem = m.next_memory[c.track->id];
    mem.searched = stamp;
    mem.ever_searched = true;
  }

  // ---- faces ----
  if (!patches) {
    detect_faces(cv::Rect(0, 0, K.width, K.height), p_.min_cascade_face_px, 0, 0, 0, 7u, 1.0);
  } else {
    for (const auto& c : m.candidates) {
      const people::Track& t = *c.track;
      // split_passes: one cascade pass per search of the track, in the sequence
      // profile_every x frontal, profile, profile_every x frontal, mirrored profile
      auto& mem = m.next_memory[t.id];
      const bool split = p_.split_passes && m.has_profile;
      const int n = std::max(1, p_.profile_every);
      const int pos = mem.pass_cycle % (n + 1);
      const unsigned passes = !split ? 7u : pos < n ? 1u : (mem.pass_cycle / (n + 1)) % 2 == 0 ? 2u : 4u;
      // a frontal pass needs the band only as wide as check 1 accepts its largest box;
      // profile boxes come out larger than frontal ones (a profile head is deeper than
      // wide): the profile passes search profile_search_ratio_min..max (1.0-1.6)
      const double max_ratio =
          passes == 1u ? p_.face_search_ratio_max : std::max(p_.face_search_ratio_max, p_.profile_search_ratio_max);
      // split_band_halves: a track whose face height is unknown gets the upper and the
      // lower half of face_z_min_m..face_z_max_m at alternate frontal passes (standing
      // heights first); the profile passes search the whole band (halving it cost
      // profile recall on the test photo)
      const unsigned kind_count = passes == 1u ? mem.frontal_passes : mem.profile_passes;
      const int half = split && p_.split_band_halves && t.face_height_m <= 0 && passes == 1u
                           ? 1 - static_cast<int>(kind_count % 2) : -1;
      const auto band = face_band(t.position_base_m, t.face_height_m, base_T_optical, K, p_, max_ratio, half);
      if (!band) continue;
      ++stats_.regions;
      const double mid = 0.5 * (p_.face_z_min_m + p_.face_z_max_m);
      const double zc = t.face_height_m > 0 ? t.face_height_m
                        : half == 0     ? 0.5 * (p_.face_z_min_m + mid)
                        : half == 1     ? 0.5 * (mid + p_.face_z_max_m)
                                        : mid;
      const double d = depth_of(t, zc);
      if (d <= 0) continue;
      const double head_px = K.fx * p_.head_width_m / d;
      // every other frontal pass over the same region rescales by half a pyramid step
      // more: the cascade's sizes (window x step^k) then fall between the previous
      // pass's, so a face whose size fell between two levels in one frame is at a level
      // in the next
      // (profile: P, M, then P, M at the other phase)
      const unsigned phase_count = (half >= 0 ? kind_count / 2 : kind_count) / (passes == 1u ? 1 : 2);
      const double phase = p_.alternate_scale_phase && split && phase_count % 2 == 1
                               ? std::sqrt(passes == 1u ? p_.patch_scale_factor : p_.profile_scale_factor) : 1.0;
      const std::size_t frontal =
          detect_faces(*band, head_px * p_.face_search_ratio_min, head_px * p_.face_search_ratio_max,
                       head_px * p_.profile_search_ratio_min, head_px * p_.profile_search_ratio_max, passes, phase);
      // a frontal detection (even one the checks reject) keeps the track on frontal
      // passes over the same half at the same scales: look again where a face was seen
      if (passes != 1u) {
        ++mem.profile_passes;
      } else if (frontal == 0) {
        ++mem.frontal_passes;
      }
      // (the pass sequence always advances: a frontal detection the checks rejected,
      // e.g. on a turned face, must not keep the profile passes from running)
      if (split) mem.pass_cycle = (mem.pass_cycle + 1) % (2 * (n + 1));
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
    // Occlusion: the line of sight ends at the first body it meets. A track nearer to
    // the camera than the matched one by more than body_radius_m, within body_radius_m
    // of the ray and taller than the ray there (its known face height + the margin, or
    // face_z_max_m + the margin), is in front of the matched track: whatever the box
    // shows lies on or before that body, so the face is matched to the nearest such
    // track instead (and the checks decide; e.g. a "face" on a sleeve, on the line of
    // sight to a wall track behind the person).
    if (best && p_.body_radius_m > 0) {
      const people::Track* front = nullptr;
      double front_s = best_s;
      for (const auto& t : tracks) {
        if (&t == best || !usable(t)) continue;
        const Eigen::Vector2d rel = t.position_base_m - cam.centre.head<2>();
        const double s = rel.dot(dxy) / dxy.squaredNorm();
        if (s <= 0 || (best_s - s) * dxy.norm() <= p_.body_radius_m || s >= front_s) continue;
        if ((rel - s * dxy).norm() > p_.body_radius_m) continue;
        const double top = (t.face_height_m > 0 ? t.face_height_m : p_.face_z_max_m) + p_.face_z_margin_m;
        if (cam.centre.z() + s * d.z() > top) continue;  // the ray passes above it
        front = &t;
        front_s = s;
      }
      if (front) {
        ++stats_.faces_rematched_occluded;
        best = front;
        best_s = front_s;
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
    // a face at a height no sitting or standing person's face has, at the matched track's
    // range (e.g. a false detection on a body, matched to a wall track behind it)
    if (face_z < p_.face_z_min_m - p_.face_z_margin_m || face_z > p_.face_z_max_m + p_.face_z_margin_m) {
      ++stats_.faces_rejected_height;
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

  // Upper body on the track's patch; true if verified.
  auto detect_upper_body = [&](const people::Track& t) {
    const double bottom = m.use_hog ? 0.0 : p_.patch_bottom_m;
    const double height = m.use_hog ? p_.patch_bottom_m + p_.patch_height_m : p_.patch_height_m;
    const auto patch = project_patch(t.position_base_m, base_T_optical, K, p_.patch_width_m, bottom, height);
    if (!patch) return false;
    Eigen::Vector2d uv;
    double depth = 0;
    if (!cam.project(Eigen::Vector3d(t.position_base_m.x(), t.position_base_m.y(), p_.patch_bottom_m + 0.5 * p_.patch_height_m),
                     uv, depth))
      return false;
    const double expected_px = K.fx * p_.upper_body_width_m / depth;
    cv::cvtColor(bgr(*patch), m.roi_grey, cv::COLOR_BGR2GRAY);
    m.found.clear();
    double s = 1.0;
    ++stats_.cascade_passes;
    if (m.use_hog) {
      // the default people model sees a ~96 px tall person in a 64x128 window
      const double person_px = K.fy * (p_.patch_bottom_m + p_.patch_height_m) / depth;
      s = std::clamp(110.0 / std::max(1.0, person_px), 0.2, p_.max_upsample);
      cv::resize(m.roi_grey, m.scaled, cv::Size(), s, s, cv::INTER_LINEAR);
      if (m.scaled.cols < 64 || m.scaled.rows < 128) {
        cv::copyMakeBorder(m.scaled, m.scaled, 0, std::max(0, 128 - m.scaled.rows), 0, std::max(0, 64 - m.scaled.cols),
                           cv::BORDER_REPLICATE);
      }
      stats_.search_pixels += static_cast<long>(m.scaled.total());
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
      stats_.search_pixels += static_cast<long>(g->total());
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
      return true;
    }
    return false;
  };

  // ---- upper bodies, only on the patches of searched tracks no face verified ----
  if (m.has_upper || m.use_hog) {
    for (const auto& c : m.candidates) {
      const people::Track& t = *c.track;
      bool done = false;
      for (const auto& o : out) done = done || o.track_id == t.id;
      if (done) continue;
      detect_upper_body(t);
    }
  }

  for (const auto& o : out) {
    auto& mem = m.next_memory[o.track_id];
    mem.verified = stamp;
    mem.ever_verified = true;
  }
  std::swap(m.memory, m.next_memory);
}

}  // namespace att::core::verify
