#include "core/pointing/body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace att::core::pointing {

namespace {
constexpr int kDu[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr int kDv[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
// 5x5 neighbourhood: the 8-neighbours first, then the ring at distance 2.
constexpr int k5Du[24] = {-1, 0, 1, -1, 1, -1, 0, 1, -2, -1, 0, 1, 2, -2, 2, -2, 2, -2, 2, -2, -1, 0, 1, 2};
constexpr int k5Dv[24] = {-1, -1, -1, 0, 0, 1, 1, 1, -2, -2, -2, -2, -2, -1, -1, 0, 0, 1, 1, 2, 2, 2, 2, 2};
constexpr float kFallbackAbdomenDiameterM = 0.30f;
constexpr int kMinSlabPoints = 8;
constexpr std::size_t kMaxArms = 8;
constexpr float kBesideBodyM = 0.15f;  // lateral band beside the abdomen counted as abdomen level
constexpr float kAboveHeadCheckM = 0.25f;  // BodyResult::above_head_points
constexpr float kSecondSeedMaxM = 0.25f;  // second seed within this of the expected abdomen point
constexpr float kCentralFraction = 0.6f;  // torso front surface from the points within 60 % of the half width
constexpr float kFrontPercentile = 0.75f; // ...and the far quarter of their depths (an arm in front is near)
constexpr int kBorderPx = 2;  // Arm::border_points: within this many pixels of the image border

// |cos| of the angle between segment p->n and the viewing ray through p, squared test.
// Segments shorter than min_step are within the depth noise, whatever their direction.
inline bool jump_pair(const Eigen::Vector3f& p, const Eigen::Vector3f& n, float cos2_th, float min_step) {
  const Eigen::Vector3f s = n - p;
  const float s2 = s.squaredNorm();
  if (s2 < min_step * min_step) return false;
  const float d = s.dot(p);  // sign irrelevant: both directions along the ray count
  return d * d > cos2_th * s2 * p.squaredNorm();
}

inline bool is_jump_edge(const Cloud& c, int u, int v, float cos2_th, float min_step_base, const NoiseModel& nm) {
  const Eigen::Vector3f& p = c.at(u, v);
  const float min_step = nm.at(min_step_base, p.z());
  for (int k = 0; k < 8; ++k) {
    const int uu = u + kDu[k], vv = v + kDv[k];
    if (uu < 0 || vv < 0 || uu >= c.width || vv >= c.height || !c.ok(uu, vv)) continue;
    if (jump_pair(p, c.at(uu, vv), cos2_th, min_step)) return true;
  }
  return false;
}
}  // namespace

void make_cloud(const hal::TofFrame& f, Cloud& out, int median_ksize, double min_amplitude_at_1m) {
  const int w = f.intrinsics.width, h = f.intrinsics.height;
  out.width = w;
  out.height = h;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  out.points.resize(n);
  out.valid.resize(n);
  const float fx = static_cast<float>(f.intrinsics.fx), fy = static_cast<float>(f.intrinsics.fy);
  const float cx = static_cast<float>(f.intrinsics.cx), cy = static_cast<float>(f.intrinsics.cy);
  if (f.depth_m.size() < n || fx <= 0 || fy <= 0) {
    std::fill(out.valid.begin(), out.valid.end(), 0);
    return;
  }
  const float* depth = f.depth_m.data();
  const bool amp_check = min_amplitude_at_1m > 0 && f.amplitude.size() >= n;
  if (amp_check || median_ksize == 3 || median_ksize == 5) {
    out.depth_in.resize(n);
    const float amp_min = static_cast<float>(min_amplitude_at_1m) * (f.amplitude_max > 0 ? f.amplitude_max : 1.f);
    for (int v = 0; v < h; ++v) {
      const float yf = (static_cast<float>(v) - cy) / fy;
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        float z = f.depth_m[i];
        if (!(z > 0.f && std::isfinite(z))) z = 0.f;
        if (amp_check && z > 0.f) {
          const float xf = (static_cast<float>(u) - cx) / fx;
          const float r2 = z * z * (1.f + xf * xf + yf * yf);  // squared range
          if (f.amplitude[i] * r2 < amp_min) z = 0.f;
        }
        out.depth_in[i] = z;
      }
    }
    depth = out.depth_in.data();
  }
  if (median_ksize == 3 || median_ksize == 5) {
    out.depth_filtered.resize(n);
    const cv::Mat src(h, w, CV_32F, out.depth_in.data());
    cv::Mat dst(h, w, CV_32F, out.depth_filtered.data());
    cv::medianBlur(src, dst, median_ksize);
    // Keep invalid pixels invalid, and do not invent depth where the median mixes
    // valid and invalid neighbours (it may return 0 there: invalid).
    for (std::size_t i = 0; i < n; ++i)
      if (out.depth_in[i] == 0.f) out.depth_filtered[i] = 0.f;
    depth = out.depth_filtered.data();
  }
  for (int v = 0; v < h; ++v) {
    const float yf = (static_cast<float>(v) - cy) / fy;
    const std::size_t row = static_cast<std::size_t>(v) * w;
    for (int u = 0; u < w; ++u) {
      const float z = depth[row + u];
      const bool ok = z > 0.f && std::isfinite(z);
      out.valid[row + u] = ok ? 1 : 0;
      const float zz = ok ? z : 0.f;
      out.points[row + u] = Eigen::Vector3f((static_cast<float>(u) - cx) / fx * zz, yf * zz, zz);
    }
  }
}

int jump_edge_filter(const Cloud& c, const PixelRect& roi, double angle_rad, std::vector<std::uint8_t>& edge,
                     double min_step_m, NoiseModel noise) {
  edge.resize(static_cast<std::size_t>(c.width) * c.height, 0);
  const float cth = static_cast<float>(std::cos(angle_rad));
  const float cos2 = cth * cth;
  int n = 0;
  for (int v = std::max(0, roi.v0); v < std::min(c.height, roi.v1); ++v) {
    for (int u = std::max(0, roi.u0); u < std::min(c.width, roi.u1); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      const bool e = c.valid[i] && is_jump_edge(c, u, v, cos2, static_cast<float>(min_step_m), noise);
      edge[i] = e ? 1 : 0;
      n += e ? 1 : 0;
    }
  }
  return n;
}

BodySegmenter::BodySegmenter(BodyParams p) : p_(p) {}

void BodySegmenter::segment(const Cloud& c, const hal::Intrinsics& intr, const Eigen::Vector3f& head,
                            const Eigen::Vector3f& up_in, BodyResult& out) {
  const int w = c.width, h = c.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  out.ok = false;
  out.body_points = 0;
  out.edge_points = 0;
  out.above_head_points = 0;
  out.arms.clear();
  if (out.arms.capacity() < kMaxArms) out.arms.reserve(kMaxArms);
  out.pointing_arm = -1;
  out.head = head;
  out.abdomen_diameter_m = 0;
  out.label.assign(n, kLabelNone);
  out.cost_m.resize(n);
  edge_.assign(n, 0);  // 0 unknown, 1 jump edge, 2 fine (lazy: only pixels the growth touches)
  queue_.resize(n);
  comp_.resize(n);
  parent_.resize(n);
  if (w == 0 || h == 0 || head.z() <= 0.f) return;

  // Body frame axes in the optical frame: up, horizontal forward (camera z projected),
  // lateral.
  const Eigen::Vector3f up = up_in.normalized();
  Eigen::Vector3f fwd = Eigen::Vector3f::UnitZ() - up * up.z();
  if (fwd.squaredNorm() < 1e-6f) fwd = Eigen::Vector3f::UnitX() - up * up.x();
  fwd.normalize();
  const Eigen::Vector3f lat = up.cross(fwd);

  const float below = static_cast<float>(p_.below_head_m), above = static_cast<float>(p_.above_head_m);
  const float horiz = static_cast<float>(p_.horizontal_m);
  NoiseModel nm;
  nm.sd_at_1m_m = static_cast<float>(p_.depth_noise_sd_at_1m_m);
  const float step_base = static_cast<float>(p_.grow_max_step_m);
  const float jump_base = static_cast<float>(p_.jump_edge_min_step_m);
  const float cth = static_cast<float>(std::cos(p_.jump_edge_angle_rad));
  const float cos2 = cth * cth;

  auto in_bounds = [&](const Eigen::Vector3f& q) {
    const Eigen::Vector3f d = q - head;
    const float dz = d.dot(up);
    if (dz < -below || dz > above) return false;
    return std::abs(d.dot(lat)) <= horiz && std::abs(d.dot(fwd)) <= horiz;
  };
  auto edge_at = [&](int u, int v) {
    const std::size_t i = static_cast<std::size_t>(v) * w + u;
    if (edge_[i] == 0) edge_[i] = is_jump_edge(c, u, v, cos2, jump_base, nm) ? 1 : 2;
    return edge_[i] == 1;
  };

  // Seed: the valid, non-edge pixel nearest (3D) to the head centroid, near its projection.
  const int pu = static_cast<int>(std::lround(intr.fx * head.x() / head.z() + intr.cx));
  const int pv = static_cast<int>(std::lround(intr.fy * head.y() / head.z() + intr.cy));
  const int win = std::max(3, static_cast<int>(0.08 * intr.fx / head.z()));
  int seed = -1;
  float best = 0.15f * 0.15f;
  for (int v = std::max(0, pv - win); v <= std::min(h - 1, pv + win); ++v)
    for (int u = std::max(0, pu - win); u <= std::min(w - 1, pu + win); ++u) {
      if (!c.ok(u, v)) continue;
      const float d2 = (c.at(u, v) - head).squaredNorm();
      if (d2 < best && !edge_at(u, v)) {
        best = d2;
        seed = v * w + u;
      }
    }
  if (seed < 0) return;

  // Region growing (BFS over the 8-neighbourhood, 3D step criterion, body bounds). The
  // cost is the distance travelled from the seed along the growth (paper V-3).
  int qh = 0, qt = 0;
  queue_[qt++] = seed;
  out.label[static_cast<std::size_t>(seed)] = kLabelBody;
  out.cost_m[static_cast<std::size_t>(seed)] = std::sqrt(best);
  parent_[static_cast<std::size_t>(seed)] = -1;
  const bool bridge = p_.grow_bridge_invalid;
  auto grow = [&]() {
    while (qh < qt) {
      const int i = queue_[qh++];
      const int u = i % w, v = i / w;
      const Eigen::Vector3f& p = c.points[static_cast<std::size_t>(i)];
      const float ci = out.cost_m[static_cast<std::size_t>(i)];
      const float st = nm.at(step_base, p.z());
      const float step2 = st * st;
      for (int k = 0; k < 8; ++k) {
        const int uu = u + kDu[k], vv = v + kDv[k];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const int j = vv * w + uu;
        const std::size_t js = static_cast<std::size_t>(j);
        if (out.label[js] != kLabelNone || !c.valid[js]) continue;
        const Eigen::Vector3f& q = c.points[js];
        const float d2 = (q - p).squaredNorm();
        if (d2 > step2 || !in_bounds(q) || edge_at(uu, vv)) continue;
        out.label[js] = kLabelBody;
        out.cost_m[js] = ci + std::sqrt(d2);
        parent_[js] = i;
        queue_[qt++] = j;
      }
      if (!bridge) continue;
      // Over one invalid pixel to the ring at pixel distance 2 (step criterion doubled).
      for (int k = 8; k < 24; ++k) {
        const int du = k5Du[k], dv = k5Dv[k];
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        if (c.valid[static_cast<std::size_t>(v + dv / 2) * w + (u + du / 2)]) continue;  // no gap in between
        const int j = vv * w + uu;
        const std::size_t js = static_cast<std::size_t>(j);
        if (out.label[js] != kLabelNone || !c.valid[js]) continue;
        const Eigen::Vector3f& q = c.points[js];
        const float d2 = (q - p).squaredNorm();
        if (d2 > 4.f * step2 || !in_bounds(q) || edge_at(uu, vv)) continue;
        out.label[js] = kLabelBody;
        out.cost_m[js] = ci + std::sqrt(d2);
        parent_[js] = i;
        queue_[qt++] = j;
      }
    }
  };
  grow();
  // Second seed (not in the paper): an arm held across in front of the neck hides it, and
  // the growth from the head stops at the chin (jump edges all round). If the body grown
  // so far does not reach the abdomen level, grow on from the valid pixel nearest to the
  // expected abdomen surface point (abdomen_centre_below_head_m below the head, about the
  // head's depth), reached "through the neck": its cost is the 3D distance from the head
  // seed and its parent the head seed, so costs and growth paths stay head-rooted.
  {
    const float ab_min_first = static_cast<float>(p_.abdomen_min_below_head_m);
    bool reached = false;
    for (int k = 0; k < qt && !reached; ++k)
      reached = -(c.points[static_cast<std::size_t>(queue_[k])] - head).dot(up) >= ab_min_first;
    if (!reached) {
      const Eigen::Vector3f expect = head - static_cast<float>(p_.abdomen_centre_below_head_m) * up;
      if (expect.z() > 0.1f) {
        const int eu = static_cast<int>(std::lround(intr.fx * expect.x() / expect.z() + intr.cx));
        const int ev = static_cast<int>(std::lround(intr.fy * expect.y() / expect.z() + intr.cy));
        const int ew = std::max(3, static_cast<int>(0.10 * intr.fx / expect.z()));
        int seed2 = -1;
        float best2 = kSecondSeedMaxM * kSecondSeedMaxM;
        for (int v = std::max(0, ev - ew); v <= std::min(h - 1, ev + ew); ++v)
          for (int u = std::max(0, eu - ew); u <= std::min(w - 1, eu + ew); ++u) {
            const std::size_t i = static_cast<std::size_t>(v) * w + u;
            if (!c.valid[i] || out.label[i] != kLabelNone) continue;
            const float d2 = (c.points[i] - expect).squaredNorm();
            if (d2 < best2 && in_bounds(c.points[i]) && !edge_at(u, v)) {
              best2 = d2;
              seed2 = static_cast<int>(i);
            }
          }
        if (seed2 >= 0) {
          const std::size_t s2 = static_cast<std::size_t>(seed2);
          queue_[qt++] = seed2;
          out.label[s2] = kLabelBody;
          out.cost_m[s2] = out.cost_m[static_cast<std::size_t>(seed)] + (c.points[s2] - c.points[static_cast<std::size_t>(seed)]).norm();
          parent_[s2] = seed;
          grow();
        }
      }
    }
  }
  // Shoulder bridge (BodyParams::shoulder_bridge_m): a multi-source breadth-first search
  // in the image from the boundary of the body's shoulder zone, through pixels of any
  // kind, up to the bridge length in pixels at the source's depth; a valid pixel not grown
  // yet within the bridge length in 3D of its source joins the body (cost and parent from
  // the source), and the growth goes on from it.
  if (p_.shoulder_bridge_m > 0) {
    const float gap = static_cast<float>(p_.shoulder_bridge_m);
    const float zone = static_cast<float>(p_.shoulder_bridge_below_head_m);
    // bridge_src_ stays -1 between frames: only the pixels a search touched are reset
    // after it (bridge_touched_), not the whole image.
    if (bridge_src_.size() != n) bridge_src_.assign(n, -1);
    bridge_steps_.resize(n);
    bridge_max_.resize(n);
    bridge_max_nd_.resize(n);
    bridge_queue_.clear();
    bridge_touched_.clear();
    const int grown = qt;
    for (int k = 0; k < grown; ++k) {
      const int i = queue_[k];
      const std::size_t is = static_cast<std::size_t>(i);
      const float dz = -(c.points[is] - head).dot(up);
      if (dz < 0.f || dz > zone) continue;
      const int u = i % w, v = i / w;
      bool boundary = false;
      for (int kk = 0; kk < 8 && !boundary; ++kk) {
        const int uu = u + kDu[kk], vv = v + kDv[kk];
        boundary = uu >= 0 && vv >= 0 && uu < w && vv < h && out.label[static_cast<std::size_t>(vv) * w + uu] == kLabelNone;
      }
      if (!boundary) continue;
      bridge_src_[is] = i;
      bridge_steps_[is] = 0;
      bridge_touched_.push_back(i);
      bridge_queue_.push_back(i);
    }
    std::size_t bh = 0;
    const int before = qt;
    const bool no_depth = p_.shoulder_bridge_no_depth_m > p_.shoulder_bridge_m;
    const float gap_nd = no_depth ? static_cast<float>(p_.shoulder_bridge_no_depth_m) : gap;
    if (no_depth) bridge_depth_steps_.assign(n, 0);
    // Search length per source (through pixels with depth / without depth), once per source.
    for (const int i : bridge_queue_) {
      const std::size_t is = static_cast<std::size_t>(i);
      const float zs = std::max(0.3f, c.points[is].z());
      const int ms = std::min(255, static_cast<int>(std::ceil(gap * intr.fx / zs)));
      const int ms_nd = no_depth ? std::min(255, static_cast<int>(std::ceil(gap_nd * intr.fx / zs))) : ms;
      bridge_max_[is] = static_cast<std::uint8_t>(ms);
      bridge_max_nd_[is] = static_cast<std::uint8_t>(ms_nd);
    }
    while (bh < bridge_queue_.size()) {
      const int i = bridge_queue_[bh++];
      const std::size_t is = static_cast<std::size_t>(i);
      const int src = bridge_src_[is];
      const Eigen::Vector3f& ps = c.points[static_cast<std::size_t>(src)];
      // Through pixels with depth (background, jump edges) the bridge length; through
      // pixels without depth (weak returns of dark clothing at range, mixed pixels) up to
      // shoulder_bridge_no_depth_m: no depth is no evidence of a gap.
      const std::size_t ss = static_cast<std::size_t>(src);
      const int max_steps = bridge_max_[ss];
      if (bridge_steps_[is] >= bridge_max_nd_[ss]) continue;
      // The 3D reach: the bridge length (or the image path walked, if longer) and, in
      // quadrature, the depth noise at the source's depth (NoiseModel's term: at 3-4 m the
      // depth of one pixel scatters by more than the bridge itself).
      float reach2 = gap * gap;
      if (no_depth) {
        const float px_m = std::max(0.3f, ps.z()) / static_cast<float>(intr.fx);  // one pixel at the source's depth
        const float noise_term = nm.at(0.f, ps.z());
        const float path_m = std::max(gap, static_cast<float>(bridge_steps_[is] + 1) * px_m);
        reach2 = path_m * path_m + noise_term * noise_term;
      }
      const int u = i % w, v = i / w;
      for (int kk = 0; kk < 8; ++kk) {
        const int uu = u + kDu[kk], vv = v + kDv[kk];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const int j = vv * w + uu;
        const std::size_t js = static_cast<std::size_t>(j);
        if (bridge_src_[js] >= 0 || out.label[js] != kLabelNone) continue;
        bridge_src_[js] = src;
        bridge_touched_.push_back(j);
        bridge_steps_[js] = static_cast<std::uint8_t>(bridge_steps_[is] + 1);
        if (no_depth) bridge_depth_steps_[js] = static_cast<std::uint8_t>(bridge_depth_steps_[is] + (c.valid[js] ? 1 : 0));
        if (c.valid[js]) {
          const Eigen::Vector3f& q = c.points[js];
          const float d2 = (q - ps).squaredNorm();
          if (d2 <= reach2 && in_bounds(q) && !edge_at(uu, vv)) {
            out.label[js] = kLabelBody;
            out.cost_m[js] = out.cost_m[static_cast<std::size_t>(src)] + std::sqrt(d2);
            parent_[js] = src;
            queue_[qt++] = j;
            continue;  // grown below; the search does not pass through new body pixels
          }
          if (no_depth && bridge_depth_steps_[js] >= max_steps) continue;  // no farther through pixels with depth
        }
        bridge_queue_.push_back(j);
      }
    }
    for (const int i : bridge_touched_) bridge_src_[static_cast<std::size_t>(i)] = -1;
    if (qt > before) {
      qh = before;
      grow();
    }
  }
  const int body_n = qt;
  out.body_points = body_n;
  out.ok = true;
  int edges = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (edge_[i] == 1) {
      ++edges;
      if (out.label[i] == kLabelNone) out.label[i] = kLabelEdge;
    }
  out.edge_points = edges;

  // Torso model. Paper V-2: the abdomen's diameter, measured 50 cm below the head; arm
  // points are those outside its horizontal projection. We keep the measurement but
  // apply it per height bin (5 cm): in each bin the torso's lateral half width (the
  // narrower side around the abdomen's centre line: an arm beside the body widens only
  // its own side) and its front surface (median depth); a point is torso if it lies
  // within half width + margin laterally and not more than front_margin in front of the
  // surface. A single disc from the abdomen lets a chest that is wider or deeper than the
  // abdomen leak into the arm segments.
  const float ab_c = static_cast<float>(p_.abdomen_centre_below_head_m);
  const float slab = static_cast<float>(p_.abdomen_slab_m) * 0.5f;
  const float bin_m = 0.05f;
  const int nbins = std::max(1, static_cast<int>(std::ceil(below / bin_m)));
  bin_count_.assign(static_cast<std::size_t>(nbins) + 1, 0);
  bin_half_.assign(static_cast<std::size_t>(nbins), -1.f);
  bin_front_.assign(static_cast<std::size_t>(nbins), 0.f);
  scratch_.resize(3 * static_cast<std::size_t>(body_n) + 8);
  float* lat_all = scratch_.data();
  float* dep_all = lat_all + body_n;
  float* tmp = dep_all + body_n;
  // Lateral centre line from the abdomen slab (median), robust to one arm.
  int ns = 0;
  for (int k = 0; k < body_n; ++k) {
    const Eigen::Vector3f d = c.points[static_cast<std::size_t>(queue_[k])] - head;
    lat_all[k] = d.dot(lat);
    dep_all[k] = d.dot(fwd);
    if (std::abs(-d.dot(up) - ab_c) <= slab) tmp[ns++] = lat_all[k];
  }
  float lat_c = 0;
  if (ns >= kMinSlabPoints) {
    std::nth_element(tmp, tmp + ns / 2, tmp + ns);
    lat_c = tmp[ns / 2];
  }
  // Counting sort of the body points by height bin.
  auto bin_of = [&](int k) {
    const float down = -(c.points[static_cast<std::size_t>(queue_[k])] - head).dot(up);
    return down < 0 ? -1 : std::min(nbins - 1, static_cast<int>(down / bin_m));
  };
  for (int k = 0; k < body_n; ++k) {
    const int b = bin_of(k);
    if (b >= 0) ++bin_count_[static_cast<std::size_t>(b) + 1];
  }
  for (int b = 0; b < nbins; ++b) bin_count_[static_cast<std::size_t>(b) + 1] += bin_count_[static_cast<std::size_t>(b)];
  order_.resize(static_cast<std::size_t>(body_n));
  {
    bin_fill_.assign(bin_count_.begin(), bin_count_.end() - 1);
    for (int k = 0; k < body_n; ++k) {
      const int b = bin_of(k);
      if (b >= 0) order_[static_cast<std::size_t>(bin_fill_[static_cast<std::size_t>(b)]++)] = k;
    }
  }
  for (int b = 0; b < nbins; ++b) {
    const int b0 = bin_count_[static_cast<std::size_t>(b)], b1 = bin_count_[static_cast<std::size_t>(b) + 1];
    const int m = b1 - b0;
    if (m < kMinSlabPoints) continue;
    for (int q = 0; q < m; ++q) tmp[q] = lat_all[order_[static_cast<std::size_t>(b0 + q)]];
    const int i5 = m / 20, i95 = m - 1 - m / 20;
    std::nth_element(tmp, tmp + i5, tmp + m);
    const float l5 = tmp[i5];
    std::nth_element(tmp, tmp + i95, tmp + m);
    const float l95 = tmp[i95];
    const float half = std::max(0.05f, std::min(lat_c - l5, l95 - lat_c));
    // Front surface: a far percentile of the depth of the central points, not their
    // median: a forearm lying across the chest covers much of a 5 cm bin, and the median
    // would put the "surface" on the arm (the arm is then torso, and a pointing arm across
    // the body falls apart into short pieces).
    int mf = 0;
    for (int q = 0; q < m; ++q) {
      const int k = order_[static_cast<std::size_t>(b0 + q)];
      if (std::abs(lat_all[k] - lat_c) < kCentralFraction * half) tmp[mf++] = dep_all[k];
    }
    if (mf < 3) continue;
    const int ip = std::min(mf - 1, static_cast<int>(kFrontPercentile * static_cast<float>(mf)));
    std::nth_element(tmp, tmp + ip, tmp + mf);
    bin_half_[static_cast<std::size_t>(b)] = half;
    bin_front_[static_cast<std::size_t>(b)] = tmp[ip];
  }
  // An arm held horizontally in front of the chest can hide a whole bin: the surface is the
  // farthest of the bin and its measured neighbours (the torso's front changes little over
  // +-5 cm of height; everything in front of it by the margin is arm).
  if (static_cast<int>(bin_front_tmp_.size()) < nbins) bin_front_tmp_.resize(static_cast<std::size_t>(nbins));
  for (int b = 0; b < nbins; ++b) {
    float f = bin_front_[static_cast<std::size_t>(b)];
    if (bin_half_[static_cast<std::size_t>(b)] > 0)
      for (int nb = std::max(0, b - 1); nb <= std::min(nbins - 1, b + 1); ++nb)
        if (bin_half_[static_cast<std::size_t>(nb)] > 0) f = std::max(f, bin_front_[static_cast<std::size_t>(nb)]);
    bin_front_tmp_[static_cast<std::size_t>(b)] = f;
  }
  for (int b = 0; b < nbins; ++b) bin_front_[static_cast<std::size_t>(b)] = bin_front_tmp_[static_cast<std::size_t>(b)];
  // Bins without enough points inherit from the nearest measured bin below, then above.
  const int ab_bin = std::min(nbins - 1, static_cast<int>(ab_c / bin_m));
  float fallback_half = bin_half_[static_cast<std::size_t>(ab_bin)] > 0 ? bin_half_[static_cast<std::size_t>(ab_bin)]
                                                                       : kFallbackAbdomenDiameterM * 0.5f;
  float fallback_front = bin_half_[static_cast<std::size_t>(ab_bin)] > 0 ? bin_front_[static_cast<std::size_t>(ab_bin)] : 0.05f;
  for (int b = nbins - 1; b >= 0; --b) {
    if (bin_half_[static_cast<std::size_t>(b)] > 0) {
      fallback_half = bin_half_[static_cast<std::size_t>(b)];
      fallback_front = bin_front_[static_cast<std::size_t>(b)];
    } else {
      bin_half_[static_cast<std::size_t>(b)] = fallback_half;
      bin_front_[static_cast<std::size_t>(b)] = fallback_front;
    }
  }
  const float radius = bin_half_[static_cast<std::size_t>(ab_bin)];
  out.abdomen_diameter_m = 2 * radius;
  out.abdomen_centre = head - ab_c * up + lat_c * lat + (bin_front_[static_cast<std::size_t>(ab_bin)] + radius) * fwd;
  const float margin = static_cast<float>(p_.abdomen_margin_m);
  const float front_margin = static_cast<float>(p_.torso_front_margin_m);
  const float head_ex2 = static_cast<float>(p_.head_exclusion_m * p_.head_exclusion_m);
  const float ab_min = static_cast<float>(p_.abdomen_min_below_head_m);
  const float head_front = static_cast<float>(p_.head_front_margin_m);

  for (int k = 0; k < body_n; ++k) {
    const std::size_t i = static_cast<std::size_t>(queue_[k]);
    const Eigen::Vector3f d = c.points[i] - head;
    if (d.dot(up) > kAboveHeadCheckM) ++out.above_head_points;
    // Head: near the head centroid, unless clearly in front of the face (a hand or
    // forearm crossing in front of it).
    if (d.squaredNorm() < head_ex2 && dep_all[k] > -head_front) {
      out.label[i] = kLabelHead;
      continue;
    }
    const int b = bin_of(k);
    const float dl = std::abs(lat_all[k] - lat_c);
    const bool in_front = b >= 0 && dep_all[k] < bin_front_[static_cast<std::size_t>(b)] - front_margin;
    // Inside the abdomen's horizontal projection (its half width, the front surface of
    // the torso at this height) = torso. Outside it but >= 40 cm below the head and
    // close beside the body = abdomen level (hips, a wide chest, a hanging forearm).
    bool torso = b >= 0 && dl < radius + margin && !in_front;
    if (!torso && !in_front && -d.dot(up) >= ab_min && dl < radius + margin + kBesideBodyM) torso = true;
    if (torso) {
      out.label[i] = (-d.dot(up) >= ab_min) ? kLabelAbdomen : kLabelBody;
    } else {
      out.label[i] = kLabelArm0;  // candidate; components below
    }
  }

  // Arm segments: region growing over the remaining points. All components first (their
  // pixels contiguous in `all`), then components joined along the growth path, then the
  // usable ones (points, geodesic length) become arms.
  // comp_ is read for body pixels only (arm candidates, growth parents): reset those.
  for (int k = 0; k < body_n; ++k) comp_[static_cast<std::size_t>(queue_[k])] = -1;
  int ncomp = 0;
  int* all = queue_.data() + body_n;  // second half of the queue buffer is free
  const int cap = static_cast<int>(n) - body_n;
  comp_start_.clear();
  int t0 = 0;
  for (int k = 0; k < body_n; ++k) {
    const int s = queue_[k];
    if (out.label[static_cast<std::size_t>(s)] != kLabelArm0 || comp_[static_cast<std::size_t>(s)] >= 0) continue;
    if (t0 >= cap) break;
    comp_start_.push_back(t0);
    int h0 = t0;
    all[t0++] = s;
    comp_[static_cast<std::size_t>(s)] = ncomp;
    while (h0 < t0) {
      const int i = all[h0++];
      const int u = i % w, v = i / w;
      const Eigen::Vector3f& p = c.points[static_cast<std::size_t>(i)];
      const float st = nm.at(step_base, p.z());
      const float step2 = st * st;
      // 5x5 neighbourhood (step threshold doubled at pixel distance 2): a thin arm's
      // silhouette loses pixels to the jump-edge filter and the torso/head labels, and a
      // one-pixel gap must not split it into pieces too short to count as an arm.
      for (int kk = 0; kk < 24; ++kk) {
        const int uu = u + k5Du[kk], vv = v + k5Dv[kk];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const int j = vv * w + uu;
        const std::size_t js = static_cast<std::size_t>(j);
        if (out.label[js] != kLabelArm0 || comp_[js] >= 0) continue;
        const float lim2 = kk < 8 ? step2 : 4.f * step2;
        if ((c.points[js] - p).squaredNorm() > lim2 || t0 >= cap) continue;
        comp_[js] = ncomp;
        all[t0++] = j;
      }
    }
    ++ncomp;
  }
  comp_start_.push_back(t0);
  // Join along the growth path (not in the paper): an arm that touches the torso (a
  // forearm against the chest, the elbow at the side) is cut into pieces by the torso
  // labels, but the region growing reached the outer piece through the inner one. From
  // each component's entry pixel (its minimum cost) walk the growth parents back towards
  // the head for up to arm_join_gap_m of path; reaching another component joins them.
  comp_root_.resize(static_cast<std::size_t>(ncomp));
  for (int q = 0; q < ncomp; ++q) comp_root_[static_cast<std::size_t>(q)] = q;
  auto root = [&](int q) {
    while (comp_root_[static_cast<std::size_t>(q)] != q) q = comp_root_[static_cast<std::size_t>(q)] = comp_root_[static_cast<std::size_t>(comp_root_[static_cast<std::size_t>(q)])];
    return q;
  };
  const float join_gap = static_cast<float>(p_.arm_join_gap_m);
  if (join_gap > 0)
    for (int q = 0; q < ncomp; ++q) {
      int entry = all[comp_start_[static_cast<std::size_t>(q)]];
      for (int m = comp_start_[static_cast<std::size_t>(q)]; m < comp_start_[static_cast<std::size_t>(q) + 1]; ++m)
        if (out.cost_m[static_cast<std::size_t>(all[m])] < out.cost_m[static_cast<std::size_t>(entry)]) entry = all[m];
      const float c0 = out.cost_m[static_cast<std::size_t>(entry)];
      for (int x = parent_[static_cast<std::size_t>(entry)]; x >= 0; x = parent_[static_cast<std::size_t>(x)]) {
        const std::size_t xs = static_cast<std::size_t>(x);
        if (c0 - out.cost_m[xs] > join_gap || out.label[xs] == kLabelHead) break;
        const int cx = comp_[xs];
        if (cx >= 0 && cx != q) {
          const int ra = root(q), rb = root(cx);
          if (ra != rb) comp_root_[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
          break;
        }
      }
    }
  // Groups in order of their first component (= order of the growth).
  comp_order_.resize(static_cast<std::size_t>(ncomp));
  for (int q = 0; q < ncomp; ++q) comp_order_[static_cast<std::size_t>(q)] = q;
  std::stable_sort(comp_order_.begin(), comp_order_.end(), [&](int x, int y) { return root(x) < root(y); });
  for (std::size_t g0 = 0; g0 < comp_order_.size();) {
    const int r = root(comp_order_[g0]);
    std::size_t g1 = g0;
    group_px_.clear();
    while (g1 < comp_order_.size() && root(comp_order_[g1]) == r) {
      const int q = comp_order_[g1++];
      for (int m = comp_start_[static_cast<std::size_t>(q)]; m < comp_start_[static_cast<std::size_t>(q) + 1]; ++m)
        group_px_.push_back(all[m]);
    }
    g0 = g1;
    const int* cq = group_px_.data();
    const int cn = static_cast<int>(group_px_.size());
    if (cn < p_.min_arm_points || out.arms.size() >= kMaxArms) {
      for (int m = 0; m < cn; ++m) out.label[static_cast<std::size_t>(cq[m])] = kLabelBody;
      continue;
    }
    float cmax = 0, cmin = std::numeric_limits<float>::max();
    float dmin = std::numeric_limits<float>::max();
    Eigen::Vector3f shoulder = Eigen::Vector3f::Zero();
    for (int m = 0; m < cn; ++m) {
      const std::size_t i = static_cast<std::size_t>(cq[m]);
      cmax = std::max(cmax, out.cost_m[i]);
      cmin = std::min(cmin, out.cost_m[i]);
      const float dd = (c.points[i] - head).squaredNorm();
      if (dd < dmin) {
        dmin = dd;
        shoulder = c.points[i];
      }
    }
    if (cmax - cmin < static_cast<float>(p_.min_arm_length_m)) {
      for (int m = 0; m < cn; ++m) out.label[static_cast<std::size_t>(cq[m])] = kLabelBody;
      continue;
    }
    // Median cost (elbow): nth_element over a copy of the costs, in the free buffer.
    if (scratch_.size() < static_cast<std::size_t>(cn)) scratch_.resize(static_cast<std::size_t>(cn));
    float* costs = scratch_.data();
    for (int m = 0; m < cn; ++m) costs[m] = out.cost_m[static_cast<std::size_t>(cq[m])];
    std::nth_element(costs, costs + cn / 2, costs + cn);
    const float med = costs[cn / 2];
    const float hb = static_cast<float>(p_.hand_cost_band_m), eb = static_cast<float>(p_.elbow_band_m);
    Eigen::Vector3f hs = Eigen::Vector3f::Zero(), es = Eigen::Vector3f::Zero();
    int hn = 0, en = 0, border_n = 0;
    bool hand_border = false, hand_cut = false;
    const int arm_label = kLabelArm0 + static_cast<int>(out.arms.size());
    for (int m = 0; m < cn; ++m) {
      const std::size_t i = static_cast<std::size_t>(cq[m]);
      const float ci = out.cost_m[i];
      const int pu = cq[m] % w, pv = cq[m] / w;
      const bool at_border = pu < kBorderPx || pv < kBorderPx || pu >= w - kBorderPx || pv >= h - kBorderPx;
      border_n += at_border ? 1 : 0;
      if (ci >= cmax - hb) {
        hs += c.points[i];
        ++hn;
        hand_border = hand_border || at_border;
        if (!hand_cut) {
          const float st = nm.at(step_base, c.points[i].z());
          for (int k = 0; k < 8 && !hand_cut; ++k) {
            const int uu = pu + kDu[k], vv = pv + kDv[k];
            if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
            const std::size_t j = static_cast<std::size_t>(vv) * w + uu;
            const std::uint8_t lj = out.label[j];
            hand_cut = (lj == kLabelBody || lj == kLabelAbdomen) && (c.points[j] - c.points[i]).squaredNorm() <= st * st;
          }
        }
      }
      if (std::abs(ci - med) <= eb) {
        es += c.points[i];
        ++en;
      }
      out.label[i] = static_cast<std::uint8_t>(arm_label);
    }
    // Anatomical elbow (BodyParams::elbow_from_hand_height_ratio): walk the region-growing
    // path back from the hand's maximum-cost pixel towards the head; the elbow is the first
    // path point at the forearm's length (from the body height) from the hand centroid.
    // The path may leave the arm segment (upper arm inside the torso's projection).
    const Eigen::Vector3f hand_c = hs / static_cast<float>(std::max(hn, 1));
    bool elbow_on_path = false;
    Eigen::Vector3f elbow_path = Eigen::Vector3f::Zero();
    if (p_.elbow_from_hand_height_ratio > 0 && body_height_m_ > 0) {
      const float lf = static_cast<float>(p_.elbow_from_hand_height_ratio) * body_height_m_;
      int tip = -1;
      for (int m = 0; m < cn && tip < 0; ++m)
        if (out.cost_m[static_cast<std::size_t>(cq[m])] >= cmax) tip = cq[m];
      for (int q = tip, guard = 0; q >= 0 && guard < body_n; q = parent_[static_cast<std::size_t>(q)], ++guard) {
        const Eigen::Vector3f& pq = c.points[static_cast<std::size_t>(q)];
        if ((pq - hand_c).norm() >= lf) {
          elbow_path = pq;
          elbow_on_path = true;
          break;
        }
      }
    }
    Arm a;
    a.points = cn;
    a.max_cost_m = cmax;
    a.min_cost_m = cmin;
    a.hand = hs / static_cast<float>(std::max(hn, 1));
    a.elbow = elbow_on_path ? elbow_path
              : en > 0      ? Eigen::Vector3f(es / static_cast<float>(en))
                            : Eigen::Vector3f(0.5f * (a.hand + shoulder));
    a.shoulder = shoulder;
    a.border_points = border_n;
    a.hand_at_border = hand_border;
    a.hand_cut = hand_cut;
    const Eigen::Vector3f arm = a.hand - a.shoulder;
    const float al = arm.norm();
    // A piece whose hand lies close to its own shoulder point is no pointing arm (a
    // shoulder top or an upper arm beside the chest whose cost span comes from the growth
    // path, not its size); its phi would be noise.
    if (al < static_cast<float>(p_.min_arm_extent_m)) {
      for (int m = 0; m < cn; ++m) out.label[static_cast<std::size_t>(cq[m])] = kLabelBody;
      continue;
    }
    a.phi_rad = al > 1e-6f ? std::acos(std::clamp(-arm.dot(up) / al, -1.f, 1.f)) : 0.0;
    out.arms.push_back(a);
  }
  double best_phi = -1;
  for (std::size_t k = 0; k < out.arms.size(); ++k)
    if (out.arms[k].phi_rad > best_phi) {
      best_phi = out.arms[k].phi_rad;
      out.pointing_arm = static_cast<int>(k);
    }
  out.roi = PixelRect{0, 0, w, h};
}

}  // namespace att::core::pointing
