#pragma once
// Synthetic ToF frames for unit tests and benchmarks: an analytic body (sphere head,
// capsule torso, arms and legs) in front of a wall, ray-cast with 3x3 supersampling so
// that the pixels on depth edges mix foreground and background like a real ToF camera.
// World frame: x forward from the camera, y left, z up; the camera sits at
// (0, 0, camera_height_m) looking along +x (level).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "hal/geometry.hpp"
#include "hal/types.hpp"

namespace att::core::pointing::testing {

struct Sphere {
  Eigen::Vector3d c;
  double r;
};
struct Capsule {
  Eigen::Vector3d a, b;
  double r;
};
struct AaBox {
  Eigen::Vector3d lo, hi;
};

struct SynthScene {
  std::vector<Sphere> spheres;
  std::vector<Capsule> capsules;
  std::vector<AaBox> boxes;
  double wall_x_m = 3.5;  ///< plane x = wall_x_m (<= 0: none)
  // Optional slanted plane n.p = d (for the jump-edge test).
  bool has_plane = false;
  Eigen::Vector3d plane_n = Eigen::Vector3d::UnitX();
  double plane_d = 0;
  /// Face texture: pixels within the head sphere's front get this amplitude pattern
  /// (only a rough two-eyes-and-mouth pattern; not enough for the cascades).
  double camera_height_m = 1.4;
};

/// A standing person at `pos` (floor point) facing the camera (-x).
struct SynthPerson {
  Eigen::Vector3d pos{2.0, 0.0, 0.0};
  double height_m = 1.75;
  /// Right arm: unit direction of the extended arm (world); zero = hanging.
  Eigen::Vector3d arm_dir = Eigen::Vector3d::Zero();
  double upper_arm_m = 0.30, forearm_m = 0.30;
  /// Bent right arm instead: elbow and hand given (world), when `bent`.
  bool bent = false;
  Eigen::Vector3d bent_elbow = Eigen::Vector3d::Zero(), bent_hand = Eigen::Vector3d::Zero();
  // Filled by add_person(): true joint positions.
  Eigen::Vector3d head, eye, shoulder, elbow, hand;
};

inline void add_person(SynthScene& s, SynthPerson& p) {
  const double k = p.height_m / 1.75;
  const Eigen::Vector3d o = p.pos;
  p.head = o + Eigen::Vector3d(0, 0, 1.63 * k);
  p.eye = p.head + Eigen::Vector3d(-0.08, 0, 0.0);
  s.spheres.push_back({p.head, 0.10});
  s.capsules.push_back({o + Eigen::Vector3d(-0.04, 0, 1.38 * k), o + Eigen::Vector3d(-0.02, 0, 1.58 * k), 0.065});  // neck
  s.capsules.push_back({o + Eigen::Vector3d(0, 0, 1.00 * k), o + Eigen::Vector3d(0, 0, 1.30 * k), 0.16});  // torso
  s.capsules.push_back({o + Eigen::Vector3d(0, -0.09, 0.05), o + Eigen::Vector3d(0, -0.09, 0.92 * k), 0.07});
  s.capsules.push_back({o + Eigen::Vector3d(0, 0.09, 0.05), o + Eigen::Vector3d(0, 0.09, 0.92 * k), 0.07});
  s.capsules.push_back({o + Eigen::Vector3d(0.0, -0.19, 1.38 * k), o + Eigen::Vector3d(0.0, 0.19, 1.38 * k), 0.07});  // shoulders
  // Left arm (person's left = world -y when facing -x) hanging.
  const Eigen::Vector3d ls = o + Eigen::Vector3d(0, -0.21, 1.40 * k);
  s.capsules.push_back({ls, ls + Eigen::Vector3d(0, -0.03, -0.58), 0.04});
  // Right arm.
  p.shoulder = o + Eigen::Vector3d(0, 0.21, 1.40 * k);
  Eigen::Vector3d dir = p.arm_dir.norm() > 0 ? p.arm_dir.normalized() : Eigen::Vector3d(0, 0.05, -1).normalized();
  p.elbow = p.bent ? p.bent_elbow : Eigen::Vector3d(p.shoulder + p.upper_arm_m * dir);
  p.hand = p.bent ? p.bent_hand : Eigen::Vector3d(p.elbow + p.forearm_m * dir);
  if (p.bent) dir = (p.hand - p.elbow).normalized();
  s.capsules.push_back({p.shoulder, p.elbow, 0.045});
  s.capsules.push_back({p.elbow, p.hand, 0.04});
  s.spheres.push_back({p.hand + 0.03 * dir, 0.045});
}

inline double hit_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Sphere& s) {
  const Eigen::Vector3d oc = o - s.c;
  const double b = oc.dot(d), c = oc.squaredNorm() - s.r * s.r, disc = b * b - c;
  if (disc < 0) return -1;
  const double t = -b - std::sqrt(disc);
  return t > 1e-6 ? t : -1;
}

inline double hit_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Capsule& c) {
  // Closest approach via sphere-swept segment: sample-free analytic cylinder + end spheres.
  double best = -1;
  auto take = [&](double t) {
    if (t > 1e-6 && (best < 0 || t < best)) best = t;
  };
  take(hit_sphere(o, d, {c.a, c.r}));
  take(hit_sphere(o, d, {c.b, c.r}));
  const Eigen::Vector3d ab = c.b - c.a;
  const double len = ab.norm();
  const Eigen::Vector3d ax = ab / len;
  const Eigen::Vector3d oa = o - c.a;
  const Eigen::Vector3d dp = d - d.dot(ax) * ax, op = oa - oa.dot(ax) * ax;
  const double A = dp.squaredNorm(), B = 2 * dp.dot(op), C = op.squaredNorm() - c.r * c.r;
  const double disc = B * B - 4 * A * C;
  if (A > 1e-12 && disc >= 0) {
    const double t = (-B - std::sqrt(disc)) / (2 * A);
    const double s = (oa + t * d).dot(ax);
    if (s >= 0 && s <= len) take(t);
  }
  return best;
}

inline double hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const AaBox& b) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < b.lo[i] || o[i] > b.hi[i]) return -1;
      continue;
    }
    double ta = (b.lo[i] - o[i]) / d[i], tb = (b.hi[i] - o[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return -1;
  }
  return t0 > 1e-6 ? t0 : -1;
}

inline double cast(const SynthScene& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = -1;
  auto take = [&](double t) {
    if (t > 1e-6 && (best < 0 || t < best)) best = t;
  };
  for (const auto& x : s.spheres) take(hit_sphere(o, d, x));
  for (const auto& x : s.capsules) take(hit_capsule(o, d, x));
  for (const auto& x : s.boxes) take(hit_box(o, d, x));
  if (s.wall_x_m > 0 && d.x() > 1e-9) take((s.wall_x_m - o.x()) / d.x());
  if (s.has_plane) {
    const double den = s.plane_n.dot(d);
    if (std::abs(den) > 1e-9) take((s.plane_d - s.plane_n.dot(o)) / den);
  }
  return best;
}

/// odom (= world here) <- optical for the level camera.
inline Eigen::Isometry3d camera_pose(const SynthScene& s) {
  Eigen::Isometry3d t = hal::optical_to_body();
  t.translation() = Eigen::Vector3d(0, 0, s.camera_height_m);
  return t;
}

inline hal::Intrinsics intrinsics(int w, int h, double hfov_deg, double vfov_deg) {
  hal::Intrinsics in;
  in.width = w;
  in.height = h;
  in.fx = (w / 2.0) / std::tan(hfov_deg * M_PI / 360.0);
  in.fy = (h / 2.0) / std::tan(vfov_deg * M_PI / 360.0);
  in.cx = (w - 1) / 2.0;
  in.cy = (h - 1) / 2.0;
  return in;
}

/// Renders depth (optical z, averaged over 3x3 sub-rays = mixed pixels at edges) and
/// amplitude (1/r^2). noise_sd_m: Gaussian depth noise (seeded).
inline void render(const SynthScene& s, const hal::Intrinsics& in, hal::TofFrame& f, double noise_sd_m = 0,
                   unsigned seed = 1) {
  f.intrinsics = in;
  const std::size_t n = static_cast<std::size_t>(in.width) * in.height;
  f.depth_m.assign(n, 0.f);
  f.amplitude.assign(n, 0.f);
  f.amplitude_max = 1.f;
  const Eigen::Isometry3d w_T_o = camera_pose(s);
  const Eigen::Vector3d o = w_T_o.translation();
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) {
      double zs = 0;
      int hits = 0;
      for (int k = 0; k < 9; ++k) {
        const double uu = u + (k % 3 - 1) / 3.0, vv = v + (k / 3 - 1) / 3.0;
        const Eigen::Vector3d d_opt((uu - in.cx) / in.fx, (vv - in.cy) / in.fy, 1.0);
        const Eigen::Vector3d d = (w_T_o.linear() * d_opt).normalized();
        const double t = cast(s, o, d);
        if (t < 0 || t > 6.0) continue;
        zs += t * d.dot(w_T_o.linear().col(2));
        ++hits;
      }
      if (hits < 9) continue;  // partial returns: leave invalid (no background)
      double z = zs / hits;
      if (noise_sd_m > 0) z += noise_sd_m * nd(rng);
      f.depth_m[static_cast<std::size_t>(v) * in.width + u] = static_cast<float>(z);
      f.amplitude[static_cast<std::size_t>(v) * in.width + u] = static_cast<float>(0.5 / (z * z));
    }
}

}  // namespace att::core::pointing::testing
