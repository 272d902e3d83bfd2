#include "drivers/sim/laser.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "drivers/sim/rng.hpp"

namespace att::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-9;
constexpr double kMixMinStep_m = 0.05;   // edges smaller than this blend into the surface noise
constexpr double kMixMaxStep_m = 2.0;    // echoes farther apart than this are separate pulses
constexpr double kMixProbability = 0.5;  // share of edges with a mixed return on the far side

struct Hit {
  double t = kInf;
  double cos_incidence = 1;
};

// ---- exact ray intersections (ray o + t d, |d| = 1, t > kEps; first entry point) ----
// Each primitive is "prepared" once per scan (everything that depends only on the ray
// origin), so the per-beam work is a few multiply-adds.

struct PreparedBox {
  Eigen::Matrix3d Rt;
  Eigen::Vector3d ol, h;
  bool skip_z = false;  // upright box cut by a level scan plane: the z slab always holds
  PreparedBox(const Box& b, const Eigen::Vector3d& o, bool level)
      : Rt(b.pose.linear().transpose()), ol(Rt * (o - b.pose.translation())), h(b.half_extents_m) {
    skip_z = level && std::abs(Rt(2, 2) - 1.0) < 1e-12;
  }
  Hit operator()(const Eigen::Vector3d& d) const {
    const Eigen::Vector3d dl = Rt * d;
    double t0 = -kInf, t1 = kInf;
    int axis = -1;
    const int n = skip_z ? 2 : 3;
    for (int k = 0; k < n; ++k) {
      if (std::abs(dl[k]) < 1e-12) {
        if (ol[k] < -h[k] || ol[k] > h[k]) return {};
        continue;
      }
      const double inv = 1.0 / dl[k];
      double ta = (-h[k] - ol[k]) * inv, tb = (h[k] - ol[k]) * inv;
      if (ta > tb) std::swap(ta, tb);
      if (ta > t0) {
        t0 = ta;
        axis = k;
      }
      t1 = std::min(t1, tb);
      if (t0 > t1) return {};
    }
    if (t0 <= kEps || axis < 0) return {};  // origin inside (or behind): no entry hit
    return {t0, std::abs(dl[axis])};
  }
};

struct PreparedSphere {
  Eigen::Vector3d m;
  double r, cc;
  PreparedSphere(const Eigen::Vector3d& c, double radius, const Eigen::Vector3d& o)
      : m(o - c), r(radius), cc(m.squaredNorm() - radius * radius) {}
  Hit operator()(const Eigen::Vector3d& d) const {
    const double b = m.dot(d);
    const double disc = b * b - cc;
    if (disc < 0) return {};
    const double t = -b - std::sqrt(disc);
    if (t <= kEps) return {};
    return {t, std::abs((m + t * d).dot(d)) / r};
  }
};

/// Finite cylinder with flat caps, or a capsule (cylinder + end spheres).
struct PreparedCylinder {
  Eigen::Vector3d w, mp;
  double L = 0, mw = 0, r = 0, C = 0;
  bool capsule = false;
  PreparedSphere sa, sb;
  PreparedCylinder(const Cylinder& c, const Eigen::Vector3d& o)
      : sa(c.a_m, c.radius_m, o), sb(c.b_m, c.radius_m, o) {
    const Eigen::Vector3d ab = c.b_m - c.a_m;
    L = ab.norm();
    w = L > 1e-12 ? Eigen::Vector3d(ab / L) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d m = o - c.a_m;
    mw = m.dot(w);
    mp = m - mw * w;
    r = c.radius_m;
    C = mp.squaredNorm() - r * r;
    capsule = c.capped_spheres;
  }
  Hit body(const Eigen::Vector3d& d) const {
    if (L < 1e-12) return {};
    const double dw = d.dot(w);
    const Eigen::Vector3d dp = d - dw * w;
    double r0 = -kInf, r1 = kInf;  // radial interval
    const double A = dp.squaredNorm();
    if (A < 1e-14) {
      if (C > 0) return {};
    } else {
      const double B = mp.dot(dp);
      const double disc = B * B - A * C;
      if (disc < 0) return {};
      const double sq = std::sqrt(disc);
      r0 = (-B - sq) / A;
      r1 = (-B + sq) / A;
    }
    double a0 = -kInf, a1 = kInf;  // axial interval
    if (std::abs(dw) < 1e-14) {
      if (mw < 0 || mw > L) return {};
    } else {
      a0 = (0 - mw) / dw;
      a1 = (L - mw) / dw;
      if (a0 > a1) std::swap(a0, a1);
    }
    const double t0 = std::max(r0, a0), t1 = std::min(r1, a1);
    if (t0 > t1 || t0 <= kEps) return {};
    if (r0 >= a0) return {t0, std::abs((mp + t0 * dp).dot(d)) / r};
    return {t0, std::abs(dw)};
  }
  Hit operator()(const Eigen::Vector3d& d) const {
    Hit h = body(d);
    if (capsule) {
      const Hit a = sa(d);
      if (a.t < h.t) h = a;
      const Hit b = sb(d);
      if (b.t < h.t) h = b;
    }
    return h;
  }
};

struct PreparedEllipsoid {
  Eigen::Matrix3d Rt, R;
  Eigen::Vector3d inv, ol;
  double C;
  PreparedEllipsoid(const Ellipsoid& e, const Eigen::Vector3d& o)
      : Rt(e.pose.linear().transpose()), R(e.pose.linear()), inv(e.radii_m.cwiseInverse()),
        ol((Rt * (o - e.pose.translation())).cwiseProduct(inv)), C(ol.squaredNorm() - 1) {}
  Hit operator()(const Eigen::Vector3d& d) const {
    const Eigen::Vector3d dl = (Rt * d).cwiseProduct(inv);
    const double A = dl.squaredNorm(), B = ol.dot(dl);
    const double disc = B * B - A * C;
    if (disc < 0) return {};
    const double t = (-B - std::sqrt(disc)) / A;
    if (t <= kEps) return {};
    const Eigen::Vector3d pl = ol + t * dl;  // on the unit sphere
    const Eigen::Vector3d n = (R * pl.cwiseProduct(inv)).normalized();
    return {t, std::abs(n.dot(d))};
  }
};

/// Bounding circle of a primitive's cut with the horizontal plane z = h.
struct Circle {
  Eigen::Vector2d c;
  double r;
};

bool cut_box(const Box& b, double h, Circle& out) {
  const Eigen::Matrix3d& R = b.pose.linear();
  double ez = 0;
  for (int j = 0; j < 3; ++j) ez += std::abs(R(2, j)) * b.half_extents_m[j];
  const Eigen::Vector3d c = b.pose.translation();
  if (h < c.z() - ez || h > c.z() + ez) return false;
  double exy = 0;
  for (int j = 0; j < 3; ++j) exy += std::hypot(R(0, j), R(1, j)) * b.half_extents_m[j];
  out = {c.head<2>(), std::min(exy, b.half_extents_m.norm())};
  return true;
}

bool cut_cylinder(const Cylinder& cy, double h, Circle& out) {
  const Eigen::Vector3d& a = cy.a_m;
  const Eigen::Vector3d& b = cy.b_m;
  const double r = cy.radius_m;
  const double zlo = std::min(a.z(), b.z()) - r, zhi = std::max(a.z(), b.z()) + r;
  if (h < zlo || h > zhi) return false;
  double u0 = 0, u1 = 1;
  const double dz = b.z() - a.z();
  if (std::abs(dz) > 1e-9) {
    double ua = (h - r - a.z()) / dz, ub = (h + r - a.z()) / dz;
    if (ua > ub) std::swap(ua, ub);
    u0 = std::max(0.0, ua);
    u1 = std::min(1.0, ub);
    if (u0 > u1) return false;
  }
  const Eigen::Vector2d p0 = (a + u0 * (b - a)).head<2>(), p1 = (a + u1 * (b - a)).head<2>();
  out = {0.5 * (p0 + p1), 0.5 * (p1 - p0).norm() + r};
  return true;
}

bool cut_ellipsoid(const Ellipsoid& e, double h, Circle& out) {
  const Eigen::Matrix3d& R = e.pose.linear();
  double ez2 = 0;
  for (int j = 0; j < 3; ++j) ez2 += (R(2, j) * e.radii_m[j]) * (R(2, j) * e.radii_m[j]);
  const Eigen::Vector3d c = e.pose.translation();
  const double ez = std::sqrt(ez2);
  if (h < c.z() - ez || h > c.z() + ez) return false;
  out = {c.head<2>(), e.radii_m.maxCoeff()};
  return true;
}


// ---- trouser legs (TrouserLeg, laser.hpp): a 64-gon cut per scan ----

constexpr int kTrouserVertices = 64;
struct TrouserTable {
  std::array<double, kTrouserVertices> c{}, s{};
};
const TrouserTable& trouser_table() {
  static const TrouserTable t = [] {
    TrouserTable r;
    for (int j = 0; j < kTrouserVertices; ++j) {
      r.c[static_cast<std::size_t>(j)] = std::cos(2 * kPi * j / kTrouserVertices);
      r.s[static_cast<std::size_t>(j)] = std::sin(2 * kPi * j / kTrouserVertices);
    }
    return r;
  }();
  return t;
}

/// cs, sn: cos / sin of 2 pi j / n, j = 0..n-1 (harmonic m of vertex j is entry m j mod n).
bool trouser_cut_impl(const TrouserLeg& t, double h, int n, const double* cs, const double* sn,
                      std::vector<Eigen::Vector2d>& out) {
  out.clear();
  const double dzab = t.hem_m.z() - t.knee_m.z();
  if (std::abs(dzab) < 1e-6) return false;
  const double u = (h - t.knee_m.z()) / dzab;  // 0 at the knee, 1 at the hem
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d axis = t.hem_m - t.knee_m;
  const Eigen::Vector2d c = (t.knee_m + u * axis).head<2>();
  // A level plane cuts the tube in its cross-section stretched by 1 / cos(tilt) along
  // the swing direction (the legs swing in the body's sagittal plane, across `lateral`).
  const double cos_tilt = std::max(0.2, std::abs(axis.z()) / axis.norm());
  const Eigen::Vector2d l = t.lateral.head<2>().normalized();
  const Eigen::Vector2d f(l.y(), -l.x());
  const double size = 1.0 - t.flare * (1.0 - u);
  const Eigen::Vector2d ea = (t.across_m * size) * l, eb = (t.deep_m * size / cos_tilt) * f;
  std::array<double, kTrouserHarmonics> ca{}, sa{};
  for (std::size_t k = 0; k < static_cast<std::size_t>(kTrouserHarmonics); ++k) {
    ca[k] = t.amp[k] * std::cos(t.phase[k]);
    sa[k] = t.amp[k] * std::sin(t.phase[k]);
  }
  out.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    double rho = 1.0;
    for (int k = 0; k < kTrouserHarmonics; ++k) {
      const auto m = static_cast<std::size_t>(((k + 2) * j) % n);  // cos((k+2) theta + phase)
      rho += ca[static_cast<std::size_t>(k)] * cs[m] - sa[static_cast<std::size_t>(k)] * sn[m];
    }
    const auto jj = static_cast<std::size_t>(j);
    out[jj] = c + rho * (cs[jj] * ea + sn[jj] * eb);
  }
  return true;
}

/// Nearest entry of a 2D ray (unit direction d from the origin) into a closed polygon
/// given by its vertices relative to the ray origin (w). t = inf if none.
Hit polygon_hit(const std::vector<Eigen::Vector2d>& w, const Eigen::Vector2d& d) {
  Hit best;
  const std::size_t n = w.size();
  double cprev = d.x() * w[n - 1].y() - d.y() * w[n - 1].x();
  for (std::size_t j = 0; j < n; ++j) {
    const double cj = d.x() * w[j].y() - d.y() * w[j].x();
    if ((cprev > 0) != (cj > 0)) {  // edge (j-1, j) crosses the ray's line
      const Eigen::Vector2d& a = w[j == 0 ? n - 1 : j - 1];
      const Eigen::Vector2d e = w[j] - a;
      const double den = cprev - cj;
      const double sfrac = std::abs(den) > 1e-300 ? cprev / den : 0.0;
      const double tt = d.dot(a + sfrac * e);
      if (tt > kEps && tt < best.t) {
        const double en = e.norm();
        best = {tt, en > 0 ? std::abs(d.x() * e.y() - d.y() * e.x()) / en : 1.0};
      }
    }
    cprev = cj;
  }
  return best;
}
}  // namespace

std::size_t laser_beam_count(const LaserProfile& p) {
  return static_cast<std::size_t>(std::lround(p.fov_deg / p.resolution_deg)) + 1;
}

void render_laser_scan(const Scene& scene, const Eigen::Isometry3d& world_T_laser, const LaserProfile& p,
                       std::uint64_t noise_seed, hal::LaserScan& out) {
  static const std::vector<TrouserLeg> kNone;
  render_laser_scan(scene, kNone, world_T_laser, p, noise_seed, out);
}

bool trouser_cut(const TrouserLeg& t, double h, int n, std::vector<Eigen::Vector2d>& out) {
  out.clear();
  if (n < 3) return false;
  if (n == kTrouserVertices) {
    const TrouserTable& tab = trouser_table();
    return trouser_cut_impl(t, h, n, tab.c.data(), tab.s.data(), out);
  }
  std::vector<double> c(static_cast<std::size_t>(n)), sn(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    c[static_cast<std::size_t>(j)] = std::cos(2 * kPi * j / n);
    sn[static_cast<std::size_t>(j)] = std::sin(2 * kPi * j / n);
  }
  return trouser_cut_impl(t, h, n, c.data(), sn.data(), out);
}

void render_laser_scan(const Scene& scene, const std::vector<TrouserLeg>& trousers,
                       const Eigen::Isometry3d& world_T_laser, const LaserProfile& p, std::uint64_t noise_seed,
                       hal::LaserScan& out) {
  const std::size_t n = laser_beam_count(p);
  const double inc = p.resolution_deg * kPi / 180.0;
  const double amin = -0.5 * (static_cast<double>(n) - 1) * inc;
  out.angle_min_rad = static_cast<float>(amin);
  out.angle_increment_rad = static_cast<float>(inc);
  out.range_min_m = static_cast<float>(p.range_min_m);
  out.range_max_m = static_cast<float>(p.range_max_m);
  out.time_increment_s = static_cast<float>(1.0 / (p.rate_hz * 360.0 / p.resolution_deg));
  out.ranges_m.resize(n);
  out.intensities.resize(n);

  const Eigen::Vector3d o = world_T_laser.translation();
  const Eigen::Matrix3d& R = world_T_laser.linear();
  const bool level = (R.col(2) - Eigen::Vector3d::UnitZ()).norm() < 1e-6;
  const double yaw = std::atan2(R(1, 0), R(0, 0));

  // Per-beam state; thread_local scratch keeps the hot path allocation-free.
  thread_local std::vector<Hit> best;
  thread_local std::vector<Eigen::Vector3d> dirs;
  best.assign(n, Hit{});
  dirs.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = amin + static_cast<double>(i) * inc;
    dirs[i] = level ? Eigen::Vector3d(std::cos(yaw + a), std::sin(yaw + a), 0.0)
                    : Eigen::Vector3d(R * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
  }

  // Beam index range(s) covered by a bounding circle; calls f(i0, i1) inclusive.
  auto for_beams = [&](const Circle* c, auto&& f) {
    if (!level || c == nullptr) {
      f(std::size_t{0}, n - 1);
      return;
    }
    const Eigen::Vector2d q = c->c - o.head<2>();
    const double D = q.norm();
    if (D - c->r > p.range_max_m) return;
    if (D <= c->r) {
      f(std::size_t{0}, n - 1);
      return;
    }
    const double half = std::asin(std::min(1.0, c->r / D)) + 1e-9;
    const double beta = std::atan2(q.y(), q.x()) - yaw;
    const double amax = amin + static_cast<double>(n - 1) * inc;
    for (int k = -1; k <= 1; ++k) {
      const double lo = std::max(beta + 2 * kPi * k - half, amin), hi = std::min(beta + 2 * kPi * k + half, amax);
      if (lo > hi) continue;
      const auto i0 = static_cast<std::size_t>(std::max(0.0, std::ceil((lo - amin) / inc - 1e-9)));
      const auto i1 = std::min(n - 1, static_cast<std::size_t>(std::floor((hi - amin) / inc + 1e-9)));
      if (i0 <= i1) f(i0, i1);
    }
  };
  thread_local std::vector<float> refl;
  refl.assign(n, 0.f);
  auto consider = [&](std::size_t i, const Hit& h, float reflectivity) {
    if (h.t < best[i].t) {
      best[i] = h;
      refl[i] = reflectivity;
    }
  };
  Circle c{Eigen::Vector2d::Zero(), 0.0};
  for (const Box& b : scene.boxes) {
    if (level && !cut_box(b, o.z(), c)) continue;
    const PreparedBox pb(b, o, level);
    for_beams(level ? &c : nullptr, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i <= i1; ++i) consider(i, pb(dirs[i]), b.material.reflectivity);
    });
  }
  for (const Cylinder& cy : scene.cylinders) {
    if (level && !cut_cylinder(cy, o.z(), c)) continue;
    const PreparedCylinder pc(cy, o);
    for_beams(level ? &c : nullptr, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i <= i1; ++i) consider(i, pc(dirs[i]), cy.material.reflectivity);
    });
  }
  for (const Ellipsoid& e : scene.ellipsoids) {
    if (level && !cut_ellipsoid(e, o.z(), c)) continue;
    const PreparedEllipsoid pe(e, o);
    for_beams(level ? &c : nullptr, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i <= i1; ++i) consider(i, pe(dirs[i]), e.material.reflectivity);
    });
  }
  thread_local std::vector<Eigen::Vector2d> cut;
  for (const TrouserLeg& tr : trousers) {
    if (!level) {  // a tilted scan plane: the mean tube as a capsule (see laser.hpp)
      Cylinder cy;
      cy.a_m = tr.knee_m;
      cy.b_m = tr.hem_m;
      cy.radius_m = 0.5 * (tr.across_m + tr.deep_m) * (1.0 - 0.5 * tr.flare);
      cy.capped_spheres = true;
      const PreparedCylinder pc(cy, o);
      for (std::size_t i = 0; i < n; ++i) consider(i, pc(dirs[i]), tr.reflectivity);
      continue;
    }
    if (!trouser_cut(tr, o.z(), kTrouserVertices, cut)) continue;
    const double u = (o.z() - tr.knee_m.z()) / (tr.hem_m.z() - tr.knee_m.z());
    const Eigen::Vector2d cc = (tr.knee_m + u * (tr.hem_m - tr.knee_m)).head<2>();
    double r2 = 0;
    for (auto& v : cut) {
      r2 = std::max(r2, (v - cc).squaredNorm());
      v -= o.head<2>();  // relative to the laser
    }
    c = Circle{cc, std::sqrt(r2)};
    for_beams(&c, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i <= i1; ++i) consider(i, polygon_hit(cut, dirs[i].head<2>()), tr.reflectivity);
    });
  }
  if (scene.has_floor && !level) {
    for (std::size_t i = 0; i < n; ++i) {
      if (dirs[i].z() < -1e-9) {
        const double t = -o.z() / dirs[i].z();
        if (t > kEps) consider(i, Hit{t, -dirs[i].z()}, scene.floor_material.reflectivity);
      }
    }
  }

  // Range noise: N(0, sd(r)) with sd(r) = noise_sd_m * min(1, 0.15 + 0.085 r / m)
  // (range_noise_sd): the profile's noise_sd_m is the datasheet repeatability (UTM-30LX:
  // sigma < 10 mm up to 10 m), reached at 10 m; at close range the real scanner is
  // quieter -- the annotated real legs at ~2.5 m fit a circle to 4.3 mm RMS, trouser
  // shape included, so the noise there is <= 4 mm (docs/people.md).
  Rng rng(noise_seed);
  thread_local std::vector<double> range;
  range.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double z = rng.normal();  // drawn for every beam: beam i's noise depends on i only
    const Hit& h = best[i];
    range[i] = std::isfinite(h.t) ? h.t + z * range_noise_sd(p, h.t) : kInf;
  }
  // Mixed ("veiling") returns at depth edges: a beam whose footprint straddles a near
  // edge and the background behind it returns a blend of both echoes. For each pair of
  // neighbouring beams more than kMixMinStep_m apart in range (and less than
  // kMixMaxStep_m, beyond which the echoes separate and the sensor reports the first),
  // the far beam is, with probability kMixProbability, replaced by a range drawn
  // uniformly between the two surfaces. From a second seeded stream, so the noise draws
  // above do not depend on where edges are.
  Rng mix(noise_seed ^ 0x6d697865645f7265ull);
  for (std::size_t i = 0; i + 1 < n && p.noise_sd_m > 0; ++i) {  // an ideal (noise-free) laser has none
    const double u = mix.uniform(), w = mix.uniform();  // drawn for every pair
    const double a = best[i].t, b = best[i + 1].t;
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    const double step = std::abs(a - b);
    if (step < kMixMinStep_m || step > kMixMaxStep_m || u >= kMixProbability) continue;
    const std::size_t far = a > b ? i : i + 1;
    const double near_t = std::min(a, b);
    if (far == i && i > 0 && std::abs(best[i - 1].t - a) > kMixMinStep_m) continue;  // isolated beam: leave it
    range[far] = near_t + w * step + (range[far] - best[far].t);  // keep that beam's noise
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Hit& h = best[i];
    const double r = range[i];
    if (!std::isfinite(h.t) || h.t > p.range_max_m || r < p.range_min_m) {
      out.ranges_m[i] = std::numeric_limits<float>::infinity();
      out.intensities[i] = 0.f;
      continue;
    }
    out.ranges_m[i] = static_cast<float>(std::min(r, p.range_max_m));
    out.intensities[i] =
        static_cast<float>(8000.0 * refl[i] * (0.2 + 0.8 * h.cos_incidence) / std::max(1.0, std::sqrt(h.t)));
  }
}

double range_noise_sd(const LaserProfile& p, double range_m) {
  return p.noise_sd_m * std::min(1.0, 0.15 + 0.085 * std::max(0.0, range_m));
}

}  // namespace att::sim
