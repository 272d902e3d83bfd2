#include "core/pointing/body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace att::core::pointing {

namespace {
constexpr int kDu[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr int kDv[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
// The jump-edge criterion only looks at segments longer than this: shorter ones are
// within the depth noise of a continuous surface, whatever their direction.
constexpr float kJumpMinStepM = 0.03f;
constexpr float kFallbackAbdomenDiameterM = 0.30f;
constexpr int kMinSlabPoints = 8;
constexpr std::size_t kMaxArms = 8;

// |cos| of the angle between segment p->n and the viewing ray through p, squared test.
inline bool jump_pair(const Eigen::Vector3f& p, const Eigen::Vector3f& n, float cos2_th) {
  const Eigen::Vector3f s = n - p;
  const float s2 = s.squaredNorm();
  if (s2 < kJumpMinStepM * kJumpMinStepM) return false;
  const float d = s.dot(p);  // sign irrelevant: both directions along the ray count
  return d * d > cos2_th * s2 * p.squaredNorm();
}

inline bool is_jump_edge(const Cloud& c, int u, int v, float cos2_th) {
  const Eigen::Vector3f& p = c.at(u, v);
  for (int k = 0; k < 8; ++k) {
    const int uu = u + kDu[k], vv = v + kDv[k];
    if (uu < 0 || vv < 0 || uu >= c.width || vv >= c.height || !c.ok(uu, vv)) continue;
    if (jump_pair(p, c.at(uu, vv), cos2_th)) return true;
  }
  return false;
}
}  // namespace

void make_cloud(const hal::TofFrame& f, Cloud& out) {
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
  for (int v = 0; v < h; ++v) {
    const float yf = (static_cast<float>(v) - cy) / fy;
    const std::size_t row = static_cast<std::size_t>(v) * w;
    for (int u = 0; u < w; ++u) {
      const float z = f.depth_m[row + u];
      const bool ok = z > 0.f && std::isfinite(z);
      out.valid[row + u] = ok ? 1 : 0;
      const float zz = ok ? z : 0.f;
      out.points[row + u] = Eigen::Vector3f((static_cast<float>(u) - cx) / fx * zz, yf * zz, zz);
    }
  }
}

int jump_edge_filter(const Cloud& c, const PixelRect& roi, double angle_rad, std::vector<std::uint8_t>& edge) {
  edge.resize(static_cast<std::size_t>(c.width) * c.height, 0);
  const float cth = static_cast<float>(std::cos(angle_rad));
  const float cos2 = cth * cth;
  int n = 0;
  for (int v = std::max(0, roi.v0); v < std::min(c.height, roi.v1); ++v) {
    for (int u = std::max(0, roi.u0); u < std::min(c.width, roi.u1); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      const bool e = c.valid[i] && is_jump_edge(c, u, v, cos2);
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
  const float step2 = static_cast<float>(p_.grow_max_step_m * p_.grow_max_step_m);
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
    if (edge_[i] == 0) edge_[i] = is_jump_edge(c, u, v, cos2) ? 1 : 2;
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
  while (qh < qt) {
    const int i = queue_[qh++];
    const int u = i % w, v = i / w;
    const Eigen::Vector3f& p = c.points[static_cast<std::size_t>(i)];
    const float ci = out.cost_m[static_cast<std::size_t>(i)];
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
      queue_[qt++] = j;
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

  // Abdomen (paper V-2): diameter measured in a slab around 50 cm below the head; its
  // horizontal projection is a disc whose front is the measured surface.
  const float ab_c = static_cast<float>(p_.abdomen_centre_below_head_m);
  const float slab = static_cast<float>(p_.abdomen_slab_m) * 0.5f;
  scratch_.clear();
  std::vector<float>& lat_v = scratch_;
  if (lat_v.capacity() < 2 * static_cast<std::size_t>(body_n)) lat_v.reserve(2 * static_cast<std::size_t>(body_n));
  int ns = 0;
  for (int k = 0; k < body_n; ++k) {
    const Eigen::Vector3f d = c.points[static_cast<std::size_t>(queue_[k])] - head;
    const float down = -d.dot(up);
    if (std::abs(down - ab_c) <= slab) {
      lat_v.push_back(d.dot(lat));
      ++ns;
    }
  }
  for (int k = 0; k < body_n; ++k) {
    const Eigen::Vector3f d = c.points[static_cast<std::size_t>(queue_[k])] - head;
    const float down = -d.dot(up);
    if (std::abs(down - ab_c) <= slab) lat_v.push_back(d.dot(fwd));
  }
  float lat_c = 0, dep_front = 0, radius = kFallbackAbdomenDiameterM * 0.5f;
  if (ns >= kMinSlabPoints) {
    auto lo = lat_v.begin(), hi = lat_v.begin() + ns;
    const auto i5 = static_cast<std::ptrdiff_t>(ns / 20), i95 = static_cast<std::ptrdiff_t>(ns - 1 - ns / 20);
    std::nth_element(lo, lo + i5, hi);
    const float l5 = lo[i5];
    std::nth_element(lo, lo + i95, hi);
    const float l95 = lo[i95];
    // Centre: the median; radius: the narrower half, because an arm hanging beside the
    // abdomen widens only its own side.
    std::nth_element(lo, lo + ns / 2, hi);
    lat_c = lo[ns / 2];
    radius = std::max(0.05f, std::min(lat_c - l5, l95 - lat_c));
    auto dl = hi, dh = lat_v.end();
    std::nth_element(dl, dl + ns / 2, dh);
    dep_front = dl[ns / 2];
  } else {
    dep_front = 0.05f;
  }
  out.abdomen_diameter_m = 2 * radius;
  const float dep_c = dep_front + radius;
  out.abdomen_centre = head - ab_c * up + lat_c * lat + dep_c * fwd;
  const float r_ex = radius + static_cast<float>(p_.abdomen_margin_m);
  const float head_ex2 = static_cast<float>(p_.head_exclusion_m * p_.head_exclusion_m);
  const float ab_min = static_cast<float>(p_.abdomen_min_below_head_m);

  for (int k = 0; k < body_n; ++k) {
    const std::size_t i = static_cast<std::size_t>(queue_[k]);
    const Eigen::Vector3f d = c.points[i] - head;
    if (d.squaredNorm() < head_ex2) {
      out.label[i] = kLabelHead;
      continue;
    }
    const float dl = d.dot(lat) - lat_c, df = d.dot(fwd) - dep_c;
    if (dl * dl + df * df < r_ex * r_ex) {
      out.label[i] = (-d.dot(up) >= ab_min) ? kLabelAbdomen : kLabelBody;
    } else {
      out.label[i] = kLabelArm0;  // candidate; components below
    }
  }

  // Arm segments: region growing over the remaining points.
  std::fill(comp_.begin(), comp_.end(), -1);
  int ncomp = 0;
  int* cq = queue_.data() + body_n;  // second half of the queue buffer is free
  const int cap = static_cast<int>(n) - body_n;
  for (int k = 0; k < body_n; ++k) {
    const int s = queue_[k];
    if (out.label[static_cast<std::size_t>(s)] != kLabelArm0 || comp_[static_cast<std::size_t>(s)] >= 0) continue;
    int h0 = 0, t0 = 0;
    cq[t0++] = s;
    comp_[static_cast<std::size_t>(s)] = ncomp;
    while (h0 < t0) {
      const int i = cq[h0++];
      const int u = i % w, v = i / w;
      const Eigen::Vector3f& p = c.points[static_cast<std::size_t>(i)];
      for (int kk = 0; kk < 8; ++kk) {
        const int uu = u + kDu[kk], vv = v + kDv[kk];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const int j = vv * w + uu;
        const std::size_t js = static_cast<std::size_t>(j);
        if (out.label[js] != kLabelArm0 || comp_[js] >= 0) continue;
        if ((c.points[js] - p).squaredNorm() > step2 || t0 >= cap) continue;
        comp_[js] = ncomp;
        cq[t0++] = j;
      }
    }
    const int cn = t0;
    ++ncomp;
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
    int hn = 0, en = 0;
    const int arm_label = kLabelArm0 + static_cast<int>(out.arms.size());
    for (int m = 0; m < cn; ++m) {
      const std::size_t i = static_cast<std::size_t>(cq[m]);
      const float ci = out.cost_m[i];
      if (ci >= cmax - hb) {
        hs += c.points[i];
        ++hn;
      }
      if (std::abs(ci - med) <= eb) {
        es += c.points[i];
        ++en;
      }
      out.label[i] = static_cast<std::uint8_t>(arm_label);
    }
    Arm a;
    a.points = cn;
    a.max_cost_m = cmax;
    a.min_cost_m = cmin;
    a.hand = hs / static_cast<float>(std::max(hn, 1));
    a.elbow = en > 0 ? Eigen::Vector3f(es / static_cast<float>(en)) : Eigen::Vector3f(0.5f * (a.hand + shoulder));
    a.shoulder = shoulder;
    const Eigen::Vector3f arm = a.hand - a.shoulder;
    const float al = arm.norm();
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
