#include "core/people/torso_detector.hpp"

#include <algorithm>
#include <cmath>

namespace att::core::people {

namespace {

// RMS of the best two-piece polyline: split at the point farthest from the chord.
double corner_rms(const Eigen::Vector2d* p, std::size_t n, std::size_t& split) {
  const Eigen::Vector2d a = p[0];
  const Eigen::Vector2d chord = p[n - 1] - a;
  const double len = chord.norm();
  split = n / 2;
  if (len > 1e-9) {
    const Eigen::Vector2d normal(-chord.y() / len, chord.x() / len);
    double best = -1;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double d = std::abs(normal.dot(p[i] - a));
      if (d > best) {
        best = d;
        split = i;
      }
    }
  }
  const std::size_t n1 = split + 1, n2 = n - split;
  const LineFit l1 = fit_line(p, n1);
  const LineFit l2 = fit_line(p + split, n2);
  const double ss = l1.rms_m * l1.rms_m * static_cast<double>(n1) + l2.rms_m * l2.rms_m * static_cast<double>(n2);
  return std::sqrt(ss / static_cast<double>(n1 + n2));
}

}  // namespace

Detections TorsoDetector::detect(const hal::LaserScan& scan) const {
  const TorsoDetectorParams& P = params_;
  thread_local ScanPoints pts;
  thread_local std::vector<Segment> segs;
  scan_to_points(scan, pts, P.max_range_m);
  segment_points(pts, P.segment_jump_m, segs);
  Detections out;
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * (P.position_sigma_m * P.position_sigma_m);
  for (const Segment& s : segs) {
    const std::size_t n = s.size();
    if (static_cast<int>(n) < P.min_points || n < 5) continue;
    const Eigen::Vector2d* p = pts.xy.data() + s.begin;
    const double width = (p[n - 1] - p[0]).norm();
    if (width < P.min_width_m || width > P.max_width_m) continue;
    if (fit_line(p, n).rms_m < P.min_line_rms_m) continue;
    // The same straightness test without the end points: the UTM-30's mixed returns at
    // a flat board's edges (a chair's back rest, 0.45 m wide: a torso's width) bend its
    // ends away from the sensor, which made the board look curved and convex
    // (RejectsChairBackRest: 1 of 160 scans before; the likely source of the empty
    // room's 6 torso detections). A torso stays curved in its middle; at half the
    // threshold no simulated torso is lost (demo 907, crowd 1872, three_people 1617,
    // pointing_lab 4901, showing 954 detections before and after; the full threshold lost
    // 18 % on demo and 95 % on showing).
    const std::size_t trim = std::max<std::size_t>(1, n / 10);
    if (n >= 2 * trim + 3 && fit_line(p + trim, n - 2 * trim).rms_m < 0.5 * P.min_line_rms_m) continue;
    std::size_t split = 0;
    if (corner_rms(p, n, split) < P.min_corner_rms_m) continue;
    // Convex towards the sensor: the point farthest from the chord lies on the sensor's
    // side of it.
    const Eigen::Vector2d chord = p[n - 1] - p[0];
    Eigen::Vector2d normal(-chord.y(), chord.x());
    if (normal.dot(-p[0]) < 0) normal = -normal;  // normal points at the sensor (origin)
    if (normal.dot(p[split] - p[0]) <= 0) continue;
    const CircleFit cf = fit_circle(p, n);
    if (!cf.ok || cf.rms_m > P.max_circle_rms_m || cf.radius_m < P.min_radius_m || cf.radius_m > P.max_radius_m)
      continue;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < n; ++i) c += p[i];
    c /= static_cast<double>(n);
    const double r = c.norm();
    Detection d;
    d.kind = Detection::Kind::kTorso;
    d.position_m = r > 1e-9 ? Eigen::Vector2d(c * ((r + P.centre_offset_m) / r)) : c;
    d.covariance_m2 = cov;
    d.width_m = width;
    d.confidence = std::clamp(1.0 - cf.rms_m / P.max_circle_rms_m, 0.05, 1.0);
    out.push_back(d);
  }
  return out;
}

}  // namespace att::core::people
