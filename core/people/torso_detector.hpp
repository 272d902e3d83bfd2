#pragma once
// Torso detection in the upper (~80 cm) laser scan (paper Sec. III-A): segments of
// torso width whose shape is elliptical. A segment is a torso if
//   - its width (first to last point) is within [min_width_m, max_width_m],
//   - it is not straight: line-fit RMS >= min_line_rms_m (rejects walls, doors), and
//     >= min_line_rms_m / 2 without its first and last 10 % of points (mixed edge
//     returns bend a flat board's ends: chair back rests),
//   - it is not a corner: the best two-line (polyline split at the point farthest from
//     the chord) fit RMS >= min_corner_rms_m (rejects box and furniture corners),
//   - it bulges towards the sensor (the middle is nearer than the chord: convex),
//   - a circle fits it: RMS <= max_circle_rms_m and radius in [min_radius_m, max_radius_m].
// Thin objects (chair legs, poles) fail the width test.
// Position: the segment centroid pushed away from the sensor by centre_offset_m (the
// scanner sees the front surface; the tracker wants the body centre). Scan frame.
//
// Thread-safety: detect() is const; scratch is per call. No I/O.
#include <vector>

#include "core/people/detection.hpp"
#include "core/people/scan_segments.hpp"
#include "hal/types.hpp"

namespace att::core::people {

struct TorsoDetectorParams {
  /// Segment split distance (m). The paper gives no value.
  double segment_jump_m = 0.15;
  int min_points = 5;
  /// Torso width seen by the scanner (m): a chest is ~0.3-0.5 m wide; the paper gives none.
  double min_width_m = 0.25;
  double max_width_m = 0.6;
  double max_range_m = 8.0;
  /// Straightness below which a segment is a wall (m, RMS to the fitted line).
  double min_line_rms_m = 0.012;
  /// Two straight pieces fitting better than this make a corner (m, RMS).
  double min_corner_rms_m = 0.006;
  /// Circle fit quality and radius bounds (m).
  double max_circle_rms_m = 0.03;
  double min_radius_m = 0.08;
  double max_radius_m = 0.6;
  /// Distance from the visible surface to the reported body centre (m).
  double centre_offset_m = 0.1;
  /// Position standard deviation reported in the covariance (m).
  double position_sigma_m = 0.07;
};

class TorsoDetector {
 public:
  explicit TorsoDetector(TorsoDetectorParams p = {}) : params_(p) {}
  /// Torsos in `scan` (scan frame, Kind::kTorso, confidence from the fit quality).
  Detections detect(const hal::LaserScan& scan) const;
  const TorsoDetectorParams& params() const { return params_; }

 private:
  TorsoDetectorParams params_;
};

}  // namespace att::core::people
