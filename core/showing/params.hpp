#pragma once
// Parameters of the showing-gesture pipeline (paper Section IV). Every threshold the
// paper gives has the paper's value as its default; the others are our choices,
// documented in docs/showing.md and bound to YAML in config/bind/showing.cpp.
namespace att::core::showing {

/// Range-image segmentation and candidate selection (paper IV-1).
struct SegmentParams {
  /// Clusters farther than this from the camera are neglected (paper IV-1: "e.g., 2 m").
  double max_distance_m = 2.0;
  /// Oriented-box size limits: the largest box extent must lie in [min, max]
  /// (paper IV-1 gives no values; ours cover a soap bar up to a cereal box plus the hand).
  double min_object_size_m = 0.04;
  double max_object_size_m = 0.40;
  /// Neighbouring pixels join a segment if their depths differ by less than
  /// edge_threshold_m + edge_threshold_per_m * depth (ToF noise grows with distance).
  double edge_threshold_m = 0.03;
  double edge_threshold_per_m = 0.02;
  /// A segment is cut to its front layer of this depth (object + the hand behind it;
  /// the torso ~0.3-0.45 m behind an object held out is cut away).
  double layer_depth_m = 0.15;
  /// Clusters with fewer valid pixels are noise.
  int min_cluster_pixels = 20;
  /// Points lower than this above the floor (odom z) are the floor and are ignored.
  double floor_margin_m = 0.06;
  /// The candidate's centre must lie within this height band (odom z).
  double min_height_m = 0.40;
  double max_height_m = 2.00;
  /// With a known head: the candidate must be at least this much closer to the camera
  /// (horizontal range) than the head, and within max_lateral_from_head_m of it.
  double min_in_front_of_head_m = 0.12;
  double max_lateral_from_head_m = 0.80;
};

/// Tracking of the candidate (constant-velocity Kalman filter as in paper III-A) and the
/// hold detector.
struct TrackParams {
  double gate_m = 0.25;                 ///< association gate on the predicted position
  double accel_sd_m_s2 = 3.0;           ///< process noise (white acceleration)
  double measurement_sd_m = 0.015;      ///< cluster centre noise
  double lost_after_s = 0.5;            ///< track dropped without an associated cluster
  /// "Held still": over the last hold_time_s of measurements, the least-squares velocity
  /// is below max_hold_speed_m_s and hold_fraction of the measured centres lie within
  /// hold_radius_m of their median. (A window, not the Kalman filter's speed: the
  /// cluster centre of a small object jumps by 3-4 cm when the forearm joins or leaves
  /// the front layer from one frame to the next; that must not end the hold.)
  double max_hold_speed_m_s = 0.10;
  double hold_time_s = 0.5;             ///< window length; the gesture is reported when it is still
  double hold_radius_m = 0.04;
  double hold_fraction = 0.8;
  double rearm_distance_m = 0.25;       ///< after an event, a new one needs this much motion
};

/// Recognition of the shown object in the colour image (paper IV-2: colour histograms +
/// local features; we use SIFT, Debian's OpenCV has no SURF).
struct RecogniseParams {
  int hue_bins = 30;
  int saturation_bins = 32;
  double roi_margin_m = 0.01;           ///< projected object mask is grown by this
  /// The colour mask is made of the cluster's points within this depth of the object's
  /// front surface (the cluster's 10th-percentile depth): the object's visible surface
  /// (a can's half: 3-4 cm; a box face held up: ~0), not the wrist and forearm behind it
  /// (>= 6 cm behind the front, which the segment's 0.15 m front layer still contains).
  double mask_depth_m = 0.05;
  double ratio_test = 0.8;              ///< Lowe's ratio test
  double ransac_reprojection_px = 3.0;  ///< affine RANSAC threshold (query pixels)
  int min_inliers = 5;                  ///< geometric (affine) inliers needed to accept a match
  double inlier_margin = 1.5;           ///< best inliers >= this * second-best inliers
  double min_histogram_similarity = 0.15;  ///< 1 - Bhattacharyya distance, to accept
  double accept_score = 0.22;           ///< combined score needed to accept (chosen on seed 1)
  double histogram_weight = 0.4;        ///< score = w * hist + (1 - w) * feature score
  double inlier_saturation = 12.0;      ///< feature score = inliers / (inliers + this)
  int max_query_features = 250;
  /// Plausible view: the reference outline mapped by the homography covers this range
  /// of the region's mask area (a box face held up: ~0.3-1; random fits: slivers or huge).
  double min_view_area_ratio = 0.08;
  double max_view_area_ratio = 3.0;
  int max_feature_candidates = 6;       ///< objects (best by histogram) whose features are matched
  int attempts = 4;                     ///< colour frames tried before "unknown" is final
};

struct ShowingParams {
  SegmentParams segment;
  TrackParams track;
  RecogniseParams recognise;
};

}  // namespace att::core::showing
