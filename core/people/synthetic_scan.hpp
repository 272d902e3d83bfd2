#pragma once
// Ray-cast synthetic laser scans for tests and benchmarks: circles (legs, poles),
// axis-aligned ellipses (torsos, rotated by yaw) and line segments (walls, boxes).
// Header-only, deterministic (noise from a seeded std::mt19937). render_utm30 adds the
// simulator's UTM-30LX error model (range-dependent noise, mixed edge returns).
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "hal/types.hpp"

namespace att::core::people::synth {

struct Circle {
  Eigen::Vector2d centre;
  double radius;
};
struct Ellipse {
  Eigen::Vector2d centre;
  double semi_x, semi_y;  ///< semi-axes (m) before rotation
  double yaw = 0.0;
};
struct Line {
  Eigen::Vector2d a, b;
};

struct World {
  std::vector<Circle> circles;
  std::vector<Ellipse> ellipses;
  std::vector<Line> lines;
};

inline double ray_circle(const Eigen::Vector2d& d, const Circle& c) {
  const double b = d.dot(c.centre);
  const double disc = b * b - (c.centre.squaredNorm() - c.radius * c.radius);
  if (disc < 0) return std::numeric_limits<double>::infinity();
  const double t = b - std::sqrt(disc);
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

inline double ray_ellipse(const Eigen::Vector2d& d, const Ellipse& e) {
  // Transform to the ellipse's unit-circle frame.
  const double c = std::cos(-e.yaw), s = std::sin(-e.yaw);
  const Eigen::Vector2d o(-(c * e.centre.x() - s * e.centre.y()), -(s * e.centre.x() + c * e.centre.y()));
  const Eigen::Vector2d dr(c * d.x() - s * d.y(), s * d.x() + c * d.y());
  const Eigen::Vector2d os(o.x() / e.semi_x, o.y() / e.semi_y), ds(dr.x() / e.semi_x, dr.y() / e.semi_y);
  const double A = ds.squaredNorm(), B = 2 * os.dot(ds), C = os.squaredNorm() - 1;
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return std::numeric_limits<double>::infinity();
  const double t = (-B - std::sqrt(disc)) / (2 * A);
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

inline double ray_line(const Eigen::Vector2d& d, const Line& l) {
  const Eigen::Vector2d e = l.b - l.a;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) < 1e-12) return std::numeric_limits<double>::infinity();
  const double t = (l.a.x() * e.y() - l.a.y() * e.x()) / den;
  const double u = (l.a.x() * d.y() - l.a.y() * d.x()) / den;
  return (t > 0 && u >= 0 && u <= 1) ? t : std::numeric_limits<double>::infinity();
}

/// A scan of `beams` beams over [angle_min, angle_min + (beams-1)*inc], range noise sd
/// `noise_m`; beams hitting nothing within range_max return +inf (no return).
inline hal::LaserScan render(const World& w, int beams, double angle_min, double inc, double noise_m = 0.0,
                             unsigned seed = 1, double range_max = 20.0) {
  hal::LaserScan s;
  s.header.frame_id = "laser";
  s.angle_min_rad = static_cast<float>(angle_min);
  s.angle_increment_rad = static_cast<float>(inc);
  s.range_min_m = 0.02f;
  s.range_max_m = static_cast<float>(range_max);
  s.ranges_m.resize(static_cast<std::size_t>(beams));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m > 0 ? noise_m : 1.0);
  for (int i = 0; i < beams; ++i) {
    const double a = static_cast<double>(s.angle(static_cast<std::size_t>(i)));
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double t = std::numeric_limits<double>::infinity();
    for (const auto& c : w.circles) t = std::min(t, ray_circle(d, c));
    for (const auto& e : w.ellipses) t = std::min(t, ray_ellipse(d, e));
    for (const auto& l : w.lines) t = std::min(t, ray_line(d, l));
    if (std::isfinite(t) && noise_m > 0) t += noise(rng);
    s.ranges_m[static_cast<std::size_t>(i)] =
        t <= range_max ? static_cast<float>(t) : std::numeric_limits<float>::infinity();
  }
  return s;
}

/// Hokuyo UTM-30LX: 1081 beams over 270 deg, with the simulator's error model
/// (drivers/sim/laser.hpp): noise_m is the datasheet sd, reached at 10 m, closer the
/// noise is noise_m * min(1, 0.15 + 0.085 r/m) (3.2 mm at 2 m for 1 cm); and at depth
/// edges (range steps of 0.05-2 m between neighbouring beams) the far-side beam returns
/// a mixed range between the two surfaces in half of the cases. noise_m = 0: ideal.
inline hal::LaserScan render_utm30(const World& w, double noise_m = 0.01, unsigned seed = 1) {
  constexpr double kPi = 3.14159265358979323846;
  hal::LaserScan s = render(w, 1081, -0.75 * kPi, 1.5 * kPi / 1080.0, 0.0, seed, 30.0);
  if (!(noise_m > 0)) return s;
  const std::size_t n = s.ranges_m.size();
  std::vector<double> truth(s.ranges_m.begin(), s.ranges_m.end()), r(n);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double z = gauss(rng);
    r[i] = std::isfinite(truth[i]) ? truth[i] + z * noise_m * std::min(1.0, 0.15 + 0.085 * truth[i]) : truth[i];
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double u = uni(rng), v = uni(rng);
    const double a = truth[i], b = truth[i + 1];
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    const double step = std::abs(a - b);
    if (step < 0.05 || step > 2.0 || u >= 0.5) continue;
    const std::size_t far = a > b ? i : i + 1;
    if (far == i && i > 0 && std::abs(truth[i - 1] - a) > 0.05) continue;
    r[far] = std::min(a, b) + v * step + (r[far] - truth[far]);
  }
  for (std::size_t i = 0; i < n; ++i)
    s.ranges_m[i] = r[i] <= 30.0 && r[i] >= s.range_min_m ? static_cast<float>(r[i]) : std::numeric_limits<float>::infinity();
  return s;
}

}  // namespace att::core::people::synth
