#include "core/people/scan_segments.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

namespace att::core::people {

void scan_to_points(const hal::LaserScan& scan, ScanPoints& out, double max_range_m) {
  out.clear();
  const std::size_t n = scan.ranges_m.size();
  out.xy.reserve(n);
  out.range_m.reserve(n);
  out.beam.reserve(n);
  // Beam directions by rotation recurrence instead of sin/cos per beam (which cost more
  // than everything else here); in double the drift over a few thousand beams is ~1e-13.
  const double a0 = scan.angle_min_rad, da = scan.angle_increment_rad;
  const double cd = std::cos(da), sd = std::sin(da);
  double c = std::cos(a0), s = std::sin(a0);
  for (std::size_t i = 0; i < n; ++i, std::tie(c, s) = std::make_pair(c * cd - s * sd, s * cd + c * sd)) {
    if (!scan.valid(i)) continue;
    const float r = scan.ranges_m[i];
    if (max_range_m > 0.0 && r > max_range_m) continue;
    out.xy.emplace_back(r * c, r * s);
    out.range_m.push_back(r);
    out.beam.push_back(static_cast<std::uint32_t>(i));
  }
}

void scan_to_reference_points(const hal::LaserScan& scan, ScanPoints& out, double max_range_m, double same_surface_m) {
  const double inc = scan.angle_increment_rad;
  const std::size_t n = scan.ranges_m.size();
  if (is_reference_resolution(inc) || n < 2 || !(std::abs(inc) > 0.0)) {
    scan_to_points(scan, out, max_range_m);
    return;
  }
  out.clear();
  const double ref = inc > 0 ? kReferenceIncrement_rad : -kReferenceIncrement_rad;
  const double span = static_cast<double>(n - 1) * inc;
  const auto m = static_cast<std::size_t>(std::floor(span / ref + 1e-9)) + 1;
  out.xy.reserve(m);
  out.range_m.reserve(m);
  out.beam.reserve(m);
  auto ok = [&](std::size_t i) {
    return scan.valid(i) && !(max_range_m > 0.0 && scan.ranges_m[i] > max_range_m);
  };
  const double a0 = scan.angle_min_rad, cd = std::cos(ref), sd = std::sin(ref);
  double c = std::cos(a0), s = std::sin(a0);
  for (std::size_t j = 0; j < m; ++j, std::tie(c, s) = std::make_pair(c * cd - s * sd, s * cd + c * sd)) {
    const double u = static_cast<double>(j) * ref / inc;
    const auto i = std::min(static_cast<std::size_t>(u), n - 1);
    const double w = u - static_cast<double>(i);
    double r;
    if (i + 1 < n && ok(i) && ok(i + 1) && std::abs(scan.ranges_m[i] - scan.ranges_m[i + 1]) <= same_surface_m) {
      r = (1.0 - w) * scan.ranges_m[i] + w * scan.ranges_m[i + 1];
    } else {
      const std::size_t k = (w < 0.5 || i + 1 >= n) ? i : i + 1;
      if (!ok(k)) continue;
      r = scan.ranges_m[k];
    }
    out.xy.emplace_back(r * c, r * s);
    out.range_m.push_back(static_cast<float>(r));
    out.beam.push_back(static_cast<std::uint32_t>(j));
  }
}

void segment_points(const ScanPoints& pts, double jump_m, std::vector<Segment>& out) {
  out.clear();
  const auto n = static_cast<std::uint32_t>(pts.size());
  if (n == 0) return;
  const double jump2 = jump_m * jump_m;
  std::uint32_t begin = 0;
  for (std::uint32_t i = 1; i < n; ++i) {
    if ((pts.xy[i] - pts.xy[i - 1]).squaredNorm() > jump2) {
      out.push_back({begin, i});
      begin = i;
    }
  }
  out.push_back({begin, n});
}

CircleFit fit_circle(const Eigen::Vector2d* p, std::size_t n) {
  CircleFit f;
  if (n < 3) return f;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += p[i];
  mean /= static_cast<double>(n);
  // Kasa fit on centred coordinates: minimise sum (u^2+v^2 + D u + E v + F)^2.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = p[i] - mean;
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    const double z = -q.squaredNorm();
    A.noalias() += row * row.transpose();
    b.noalias() += row * z;
  }
  const double det = A.determinant();
  if (!(std::abs(det) > 1e-18)) return f;
  const Eigen::Vector3d s = A.ldlt().solve(b);
  const Eigen::Vector2d c(-s(0) / 2.0, -s(1) / 2.0);
  const double r2 = c.squaredNorm() - s(2);
  if (!(r2 > 0.0) || !std::isfinite(r2)) return f;
  f.centre_m = c + mean;
  f.radius_m = std::sqrt(r2);
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = (p[i] - f.centre_m).norm() - f.radius_m;
    ss += d * d;
  }
  f.rms_m = std::sqrt(ss / static_cast<double>(n));
  f.ok = std::isfinite(f.radius_m) && std::isfinite(f.rms_m);
  return f;
}

LineFit fit_line(const Eigen::Vector2d* p, std::size_t n) {
  LineFit f;
  if (n == 0) return f;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += p[i];
  mean /= static_cast<double>(n);
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = p[i] - mean;
    sxx += q.x() * q.x();
    sxy += q.x() * q.y();
    syy += q.y() * q.y();
  }
  // Principal direction of the 2x2 scatter matrix (closed form).
  const double theta = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  f.point_m = mean;
  f.direction = Eigen::Vector2d(std::cos(theta), std::sin(theta));
  const Eigen::Vector2d normal(-f.direction.y(), f.direction.x());
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = normal.dot(p[i] - mean);
    ss += d * d;
  }
  f.rms_m = std::sqrt(ss / static_cast<double>(n));
  return f;
}

namespace {

double median_of(std::vector<double>& v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  double med = v[m];
  if (v.size() % 2 == 0) {
    const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
    med = 0.5 * (med + lo);
  }
  return med;
}


/// Jumps from segment idx to the nearest segment before / after it that is not
/// background (middle point more than kBackgroundMargin_m farther than idx's), capped at
/// kJumpCap_m.
void context_jumps(const ScanPoints& pts, const std::vector<Segment>& segs, std::size_t idx, float& prev,
                   float& next) {
  // The search runs to kFeatureCap_m, not to the cap: a background segment farther
  // than the cap along the scan can hide a nearer non-background one behind it in scan
  // order (the other leg beyond a far wall slice).
  const double cap = kFeatureCap_m;
  const Segment s = segs[idx];
  auto mid_range = [&](const Segment& t) { return static_cast<double>(pts.range_m[(t.begin + t.end - 1) / 2]); };
  const double far = mid_range(s) + kBackgroundMargin_m;
  double jp = cap, jn = cap;
  for (std::size_t j = idx; j-- > 0;) {
    const double d = (pts.xy[segs[j].end - 1] - pts.xy[s.begin]).norm();
    if (d >= cap) break;  // everything farther along the scan is capped anyway
    if (mid_range(segs[j]) > far) continue;
    jp = d;
    break;
  }
  for (std::size_t j = idx + 1; j < segs.size(); ++j) {
    const double d = (pts.xy[segs[j].begin] - pts.xy[s.end - 1]).norm();
    if (d >= cap) break;
    if (mid_range(segs[j]) > far) continue;
    jn = d;
    break;
  }
  prev = static_cast<float>(std::min(jp, kJumpCap_m));
  next = static_cast<float>(std::min(jn, kJumpCap_m));
}

}  // namespace

LegFeatures cheap_leg_features(const ScanPoints& pts, const std::vector<Segment>& segs, std::size_t idx) {
  LegFeatures f;
  f.fill(0.f);
  const Segment s = segs[idx];
  const std::size_t n = s.size();
  f[kFeatPointCount] = static_cast<float>(n);
  if (n == 0) return f;
  const Eigen::Vector2d* p = pts.xy.data() + s.begin;
  context_jumps(pts, segs, idx, f[kFeatJumpPrev], f[kFeatJumpNext]);
  f[kFeatWidth] = static_cast<float>((p[n - 1] - p[0]).norm());
  return f;
}

SegmentDescription describe_segment(const ScanPoints& pts, const std::vector<Segment>& segs, std::size_t idx) {
  SegmentDescription d;
  const Segment s = segs[idx];
  d.segment = s;
  const Eigen::Vector2d* p = pts.xy.data() + s.begin;
  const std::size_t n = s.size();
  LegFeatures& f = d.features;
  f.fill(0.f);
  f[kFeatPointCount] = static_cast<float>(n);
  if (n == 0) return d;

  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) c += p[i];
  c /= static_cast<double>(n);
  d.centroid_m = c;

  double var = 0;
  for (std::size_t i = 0; i < n; ++i) var += (p[i] - c).squaredNorm();
  f[kFeatStdCentroid] = static_cast<float>(std::sqrt(var / static_cast<double>(n)));

  thread_local std::vector<double> xs, ys;
  xs.resize(n);
  ys.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = p[i].x();
    ys[i] = p[i].y();
  }
  const Eigen::Vector2d med(median_of(xs), median_of(ys));
  double dev = 0;
  for (std::size_t i = 0; i < n; ++i) dev += (p[i] - med).norm();
  f[kFeatMeanDevMedian] = static_cast<float>(dev / static_cast<double>(n));

  const double cap = kFeatureCap_m;
  context_jumps(pts, segs, idx, f[kFeatJumpPrev], f[kFeatJumpNext]);

  d.width_m = (p[n - 1] - p[0]).norm();
  f[kFeatWidth] = static_cast<float>(d.width_m);

  f[kFeatLinearity] = static_cast<float>(fit_line(p, n).rms_m);
  const CircleFit cf = fit_circle(p, n);
  f[kFeatCircularity] = static_cast<float>(cf.ok ? std::min(cap, cf.rms_m) : 0.0);
  f[kFeatRadius] = static_cast<float>(cf.ok ? std::min(cap, cf.radius_m) : cap);

  double len = 0, len2 = 0;
  for (std::size_t i = 1; i < n; ++i) {
    const double l = (p[i] - p[i - 1]).norm();
    len += l;
    len2 += l * l;
  }
  f[kFeatBoundaryLength] = static_cast<float>(len);
  if (n >= 2) {
    const double m = len / static_cast<double>(n - 1);
    f[kFeatBoundaryRegularity] = static_cast<float>(std::sqrt(std::max(0.0, len2 / static_cast<double>(n - 1) - m * m)));
  }

  if (n >= 3) {
    double curv = 0, ang = 0;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const Eigen::Vector2d a = p[i] - p[i - 1];
      const Eigen::Vector2d b = p[i + 1] - p[i];
      const Eigen::Vector2d e = p[i + 1] - p[i - 1];
      const double cross = a.x() * b.y() - a.y() * b.x();
      const double denom = a.norm() * b.norm() * e.norm();
      // Curvature of the circle through three points: 4 * area / (product of sides).
      if (denom > 1e-12) curv += 2.0 * std::abs(cross) / denom;
      ang += std::abs(std::atan2(cross, a.dot(b)));
    }
    const double m = static_cast<double>(n - 2);
    f[kFeatMeanCurvature] = static_cast<float>(std::min(1000.0, curv / m));
    f[kFeatMeanAngularDiff] = static_cast<float>(ang / m);
  }
  f[kFeatRange] = static_cast<float>(c.norm());
  return d;
}

}  // namespace att::core::people
