#pragma once
// Scoring of point detections against annotated points (leg detector training labels
// and evaluation). Pure functions.
//
// Matching: one-to-one, greedy by distance -- all (detection, annotation) pairs closer
// than max_dist_m are taken in order of increasing distance, each detection and each
// annotation used at most once.
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace att::core::people {

/// Pairs (detection index, annotation index).
std::vector<std::pair<int, int>> greedy_match(const std::vector<Eigen::Vector2d>& detections,
                                              const std::vector<Eigen::Vector2d>& annotations, double max_dist_m);

/// Training labels for candidate centroids: 1 if within positive_radius_m of an
/// annotation, 0 if farther than ignore_radius_m from every annotation, -1 (ambiguous,
/// leave out) in between. ignore_radius_m <= positive_radius_m disables the band.
std::vector<int> label_points(const std::vector<Eigen::Vector2d>& points, const std::vector<Eigen::Vector2d>& annotations,
                              double positive_radius_m, double ignore_radius_m);

/// Labels with the two-leg class (LegClass in leg_detector.hpp): label_points' rule on
/// the centroids, then a leg (1) whose segment is at least two_leg_min_width_m wide is
/// 2, a whole person's lower body in one segment (both legs, or a coat over both).
/// two_leg_min_width_m <= 0: no class 2.
std::vector<int> label_two_leg_segments(const std::vector<Eigen::Vector2d>& centroids,
                                        const std::vector<double>& widths_m,
                                        const std::vector<Eigen::Vector2d>& annotations, double positive_radius_m,
                                        double ignore_radius_m, double two_leg_min_width_m);

/// One evaluated frame: every candidate with its score, and the annotations.
struct ScoredFrame {
  std::vector<Eigen::Vector2d> candidates_m;
  std::vector<double> scores;
  std::vector<Eigen::Vector2d> annotations_m;
};

struct PrPoint {
  double threshold = 0, precision = 0, recall = 0;
  long tp = 0, fp = 0, fn = 0;
};

/// Precision/recall when candidates with score >= threshold are detections (matched
/// per frame). precision = 1 when there are no detections.
PrPoint evaluate_at(const std::vector<ScoredFrame>& frames, double threshold, double max_dist_m);

/// The precision-recall curve over every distinct score (highest threshold first), and
/// average precision = area under the interpolated curve (precision made monotone, as in
/// PASCAL VOC 2010+), recall from 0 to the highest reached.
struct PrCurve {
  std::vector<PrPoint> points;
  double average_precision = 0;
};
PrCurve precision_recall_curve(const std::vector<ScoredFrame>& frames, double max_dist_m);

}  // namespace att::core::people
