#include "core/people/leg_detector_augment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/people/scan_segments.hpp"

namespace att::core::people {

double recede_noise_sd(const RecedeParams& p, double range_m) {
  return p.noise_sd_m * std::min(1.0, 0.15 + 0.085 * std::max(0.0, range_m));
}

namespace {

/// Standard normal draws from a 64-bit Mersenne twister (Box-Muller), the same on every
/// standard library (std::normal_distribution is implementation-defined).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : g_(seed) {}
  double operator()() {
    constexpr double kTwoPi = 6.283185307179586;
    const double u1 = (static_cast<double>(g_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(g_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::mt19937_64 g_;
};

}  // namespace

hal::LaserScan recede_scan(const hal::LaserScan& scan, const RecedeParams& p) {
  hal::LaserScan out;
  out.header = scan.header;
  out.angle_min_rad = scan.angle_min_rad;
  const double span = static_cast<double>(scan.ranges_m.size()) * scan.angle_increment_rad -
                      static_cast<double>(scan.angle_increment_rad);
  const double inc_out = p.increment_rad > 0 && scan.angle_increment_rad != 0.f
                             ? std::copysign(p.increment_rad, static_cast<double>(scan.angle_increment_rad))
                             : static_cast<double>(scan.angle_increment_rad);
  out.angle_increment_rad = static_cast<float>(inc_out);
  out.range_min_m = scan.range_min_m;
  out.range_max_m = scan.range_max_m;
  out.time_increment_s = scan.time_increment_s;
  const std::size_t n =
      scan.ranges_m.empty() || inc_out == 0.0 ? 0 : static_cast<std::size_t>(std::floor(span / inc_out + 1e-9)) + 1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> best(n, kInf), orig(n, 0.0);
  out.ranges_m.assign(n, std::numeric_limits<float>::infinity());
  if (n == 0) return out;

  ScanPoints pts;
  scan_to_points(scan, pts);
  if (!p.moves.empty()) {
    std::vector<Eigen::Vector2d> moved = pts.xy;
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (const auto& m : p.moves)
        if ((pts.xy[i] - m.centre_m).norm() < m.radius_m) {
          moved[i] = pts.xy[i] + m.offset_m;
          break;
        }
    for (std::size_t i = 0; i < pts.size(); ++i) {
      pts.xy[i] = moved[i];
      pts.range_m[i] = static_cast<float>(moved[i].norm());
    }
  }
  const Eigen::Vector2d o(-p.back_m, 0.0);
  const double a0 = scan.angle_min_rad, inc = out.angle_increment_rad;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    if (pts.xy[i].x() < p.min_x_m || pts.xy[i + 1].x() < p.min_x_m || (pts.xy[i + 1] - pts.xy[i]).norm() > p.link_m)
      continue;
    const Eigen::Vector2d a = p.scale * pts.xy[i];
    const Eigen::Vector2d b = p.scale * pts.xy[i + 1];
    // Beams of the virtual scanner whose direction lies between a and b (seen from o).
    const double ta = std::atan2(a.y() - o.y(), a.x() - o.x());
    const double tb = std::atan2(b.y() - o.y(), b.x() - o.x());
    const double lo = std::min(ta, tb), hi = std::max(ta, tb);
    const double ua = (lo - a0) / inc, ub = (hi - a0) / inc;
    const long k0 = std::max(0L, static_cast<long>(std::ceil(std::min(ua, ub))));
    const long k1 = std::min(static_cast<long>(n) - 1, static_cast<long>(std::floor(std::max(ua, ub))));
    const Eigen::Vector2d e = b - a;
    for (long k = k0; k <= k1; ++k) {
      const double th = a0 + static_cast<double>(k) * inc;
      const Eigen::Vector2d d(std::cos(th), std::sin(th));
      // o + t d = a + s e  ->  t d - s e = a - o
      const double det = -d.x() * e.y() + d.y() * e.x();
      if (std::abs(det) < 1e-12) continue;
      const Eigen::Vector2d w = a - o;
      const double t = (-w.x() * e.y() + w.y() * e.x()) / det;
      const double s = (d.x() * w.y() - d.y() * w.x()) / det;
      if (t <= 0 || s < -1e-9 || s > 1 + 1e-9) continue;
      const auto ku = static_cast<std::size_t>(k);
      if (t < best[ku]) {
        best[ku] = t;
        orig[ku] = p.scale * ((1.0 - s) * static_cast<double>(pts.range_m[i]) + s * static_cast<double>(pts.range_m[i + 1]));
      }
    }
  }
  // Noise for every beam in beam order (beam k's draw depends on k and the seed only).
  Normal normal(p.seed);
  for (std::size_t k = 0; k < n; ++k) {
    const double z = normal();
    if (!std::isfinite(best[k])) continue;
    const double sd_new = recede_noise_sd(p, best[k]), sd_old = recede_noise_sd(p, orig[k]);
    const double extra = std::sqrt(std::max(0.0, sd_new * sd_new - sd_old * sd_old));
    out.ranges_m[k] = static_cast<float>(best[k] + z * extra);
  }
  return out;
}

}  // namespace att::core::people
