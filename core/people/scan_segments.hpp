#pragma once
// Scan segmentation and segment geometry shared by the leg and torso detectors.
//
// A scan is turned into Cartesian points (sensor frame, metres; invalid beams dropped),
// then cut into segments wherever two consecutive valid points are farther apart than
// a jump threshold (Euclidean distance, metres). Segments are index ranges into the
// point buffer, so segmenting allocates nothing once the buffers have grown.
//
// Pure functions; no I/O; not thread-safe only in the sense that output buffers belong
// to the caller.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hal/types.hpp"

namespace att::core::people {

/// Valid beams of a scan as points in the scan frame.
struct ScanPoints {
  std::vector<Eigen::Vector2d> xy;  ///< metres, sensor frame (x forward, y left)
  std::vector<float> range_m;       ///< range of each point
  std::vector<std::uint32_t> beam;  ///< beam index of each point in the scan

  void clear() {
    xy.clear();
    range_m.clear();
    beam.clear();
  }
  std::size_t size() const { return xy.size(); }
};

/// Half-open range [begin, end) of consecutive points of one ScanPoints.
struct Segment {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
  std::uint32_t size() const { return end - begin; }
};

/// Angular resolution the leg features are computed at: the scanner of the annotated
/// training data (leg_tracker's bags: 768 beams over 270 deg, 0.352 deg). Point counts,
/// point spacing and the noise-to-spacing ratio behind the curvature features all depend
/// on the resolution, so scans of other scanners are resampled to it first
/// (scan_to_reference_points), and one model serves every scanner.
inline constexpr double kReferenceIncrement_rad = 4.71238898038469 / 767.0;
/// True if a scan's increment is within 1 % of the reference (no resampling needed).
inline bool is_reference_resolution(double increment_rad) {
  const double s = std::abs(increment_rad) / kReferenceIncrement_rad;
  return std::abs(s - 1.0) < 1e-2;
}

/// Fills `out` with the valid beams of `scan` (range within [range_min, range_max],
/// finite) and, if max_range_m > 0, closer than max_range_m.
void scan_to_points(const hal::LaserScan& scan, ScanPoints& out, double max_range_m = 0.0);

/// Like scan_to_points, but if the scan's angular increment is not the reference one
/// (kReferenceIncrement_rad), the scan is first resampled to the reference angles over
/// the same field of view: the range at a reference angle is interpolated linearly
/// between the two beams either side when both are valid and within same_surface_m of
/// each other, else taken from the nearer beam (dropped if that one is invalid). Reference
/// scans go through scan_to_points unchanged (bit for bit the same points). `beam` then
/// holds reference-grid indices.
void scan_to_reference_points(const hal::LaserScan& scan, ScanPoints& out, double max_range_m = 0.0,
                              double same_surface_m = 0.05);

/// Splits the points at Euclidean jumps > jump_m between consecutive points. Every point
/// belongs to exactly one segment; segments keep scan order.
void segment_points(const ScanPoints& pts, double jump_m, std::vector<Segment>& out);

/// Least-squares circle fit (algebraic / Kasa, then the residual is geometric).
struct CircleFit {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  double rms_m = 0.0;  ///< RMS of |p - centre| - radius
  bool ok = false;     ///< false for < 3 points or collinear points
};
CircleFit fit_circle(const Eigen::Vector2d* p, std::size_t n);

/// Total-least-squares line fit.
struct LineFit {
  Eigen::Vector2d point_m = Eigen::Vector2d::Zero();  ///< centroid
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
  double rms_m = 0.0;  ///< RMS orthogonal distance to the line
};
LineFit fit_line(const Eigen::Vector2d* p, std::size_t n);

// ---------------------------------------------------------------- leg features ----

/// The Arras et al. (ICRA 2007) segment features, plus range (as in Leigh et al., ICRA
/// 2015, where the point count depends on distance). Order is the model's input order:
/// changing it invalidates shipped models (bump kLegFeatureVersion).
///
/// Version 2 changed the two context features (jump distance to the previous / next
/// segment): a neighbouring segment that lies behind this one -- its middle point more
/// than kBackgroundMargin_m farther from the sensor than this segment's -- is
/// background and is skipped; the jump is to the nearest segment on that side that is
/// not background, capped at kJumpCap_m. A wall behind a leg, or the wall seen between
/// a person's two legs, then looks like the open halls of the real training recordings
/// (nothing near, or the other leg), while a neighbour beside or in front (the other
/// leg, an occluder, clutter at the same depth) still counts; beyond 1.5 m every
/// neighbour looks alike.
/// Version 1 used the adjacent segment whatever its depth, and the real-data model
/// rejected legs in front of walls (docs/eval/legs.md, "Tried and dropped").
enum LegFeature : int {
  kFeatPointCount = 0,     ///< number of points
  kFeatStdCentroid,        ///< std of point distances from the centroid (m)
  kFeatMeanDevMedian,      ///< mean distance from the median point (m)
  kFeatJumpPrev,           ///< distance to the nearest non-background segment before this one (m; kJumpCap_m)
  kFeatJumpNext,           ///< distance to the nearest non-background segment after this one (m; kJumpCap_m)
  kFeatWidth,              ///< first-to-last point distance (m)
  kFeatLinearity,          ///< RMS residual of the line fit (m)
  kFeatCircularity,        ///< RMS residual of the circle fit (m)
  kFeatRadius,             ///< fitted circle radius (m; capped)
  kFeatBoundaryLength,     ///< sum of consecutive point distances (m)
  kFeatBoundaryRegularity, ///< std of consecutive point distances (m)
  kFeatMeanCurvature,      ///< mean discrete curvature over point triples (1/m)
  kFeatMeanAngularDiff,    ///< mean |turn angle| between consecutive boundary vectors (rad)
  kFeatRange,              ///< distance of the centroid from the sensor (m)
  kLegFeatureCount
};
inline constexpr int kLegFeatureVersion = 2;
using LegFeatures = std::array<float, kLegFeatureCount>;

/// Cap for the radius of nearly straight segments and the circle residual (m).
inline constexpr double kFeatureCap_m = 5.0;
/// Cap of the jump features (m); also their value when there is no non-background
/// neighbour. Version 1 capped at kFeatureCap_m.
inline constexpr double kJumpCap_m = 1.5;
/// A neighbouring segment whose middle point is more than this farther from the sensor
/// than a segment's middle point is background for that segment's jump features (m).
/// Margin and cap were chosen together among 0.2-0.8 m and 0.6-5 m (docs/eval/legs.md,
/// "Tried and dropped"): with 0.5 / 1.5 m the simulated recall is as high as for any
/// variant that keeps the real floors of LegDetectorData.*, and the real validation AP
/// (train on positives 1-4, test on positive_6) is above version 1's.
inline constexpr double kBackgroundMargin_m = 0.5;

struct SegmentDescription {
  Segment segment;
  Eigen::Vector2d centroid_m = Eigen::Vector2d::Zero();
  double width_m = 0.0;
  LegFeatures features{};
};

/// Describes segment `idx` of `segs` (the non-background neighbours give the jump features).
SegmentDescription describe_segment(const ScanPoints& pts, const std::vector<Segment>& segs, std::size_t idx);

/// Only the cheap features of segment idx -- point count, width, jump to the previous and
/// next non-background segment -- bit for bit as describe_segment computes them; the
/// others are 0.
LegFeatures cheap_leg_features(const ScanPoints& pts, const std::vector<Segment>& segs, std::size_t idx);

}  // namespace att::core::people
