#pragma once
// Semi-automatic person labels for recordings from a stationary scanner (issue 16: more
// annotated real scans of people near the scanner, alone, standing). Used offline by
// `attention-train annotate-legs`; the labels it proposes are written to a CSV that
// `attention-train legs --labels` trains on.
//
// The rule (no classifier involved, so the labels do not inherit the leg model's misses):
// 1. Background: per beam, the background_percentile of its ranges over the whole
//    recording. A point is foreground if it is more than foreground_margin_m nearer than
//    its beam's background (or its beam has almost never a return).
// 2. Candidates are the leg detector's own segments (segmentation and size pre-filter of
//    LegDetectorParams, so the training rows are the segments the detector will see). A
//    candidate is foreground if at least foreground_fraction of its points are.
// 3. Foreground candidates whose centroids lie within group_m of each other (single
//    linkage) are one blob; blobs are linked scan to scan (greedy nearest, link_m,
//    max_missed scans of coasting).
// 4. A track is a person if it lives at least min_scans scans and its blobs span at least
//    min_travel_m (people walk in and out; a box, a chair, a pillar does not move). Every
//    scan of such a track is labelled, including those in which the person stands still.
// 5. Labels per candidate: person-track blob -> leg (1), or two legs in one segment (2)
//    if the blob is a single segment at least two_leg_width_m wide; blobs wider than
//    max_blob_extent_m (two people side by side, a person beside a moving object),
//    foreground candidates of other tracks and mixed candidates -> ignore (-1);
//    background candidates (at most background_fraction foreground) -> not a person (0).
// Known limits: anything leg-sized that moves a metre (a trolley, a dog, a door leaf cut
// into segments) becomes a "person"; a person standing still through the whole recording
// is background. Pure function; no I/O.
#include <Eigen/Core>
#include <vector>

#include "core/people/leg_detector.hpp"
#include "hal/types.hpp"

namespace att::core::people {

struct AutoLabelParams {
  double background_percentile = 0.9;
  double foreground_margin_m = 0.3;
  double foreground_fraction = 0.7;
  double background_fraction = 0.2;
  double group_m = 0.6;
  double max_blob_extent_m = 0.8;
  double link_m = 0.5;
  int max_missed = 3;
  int min_scans = 8;
  double min_travel_m = 1.0;
  double motion_window_s = 2.0;
  double motion_min_m = 0.3;
  double two_leg_width_m = 0.25;
};

struct AutoLabel {
  std::size_t scan = 0;                       ///< index into the scans given
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  ///< segment centroid, scan frame
  int label = 0;                              ///< 1 leg, 2 two legs in one segment, -1 ignore, 0 not a person
  int points = 0;
  double width_m = 0.0;
  int track = -1;                             ///< blob track id (-1: none)
};

/// Labels every candidate segment of every scan (one row per candidate, in scan order).
/// All scans must come from the same, unmoving scanner with the same beam layout.
/// Throws std::invalid_argument if the scans' beam counts differ.
std::vector<AutoLabel> auto_label_people(const std::vector<hal::LaserScan>& scans, const LegDetectorParams& p,
                                         const AutoLabelParams& a);

}  // namespace att::core::people
