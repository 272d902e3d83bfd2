#pragma once
// Leave-one-bag-out cross-validation of the leg classifier on its training bags
// (`attention-train legs --cv`): a variant of the training settings is chosen on the
// training bags only, without looking at held-out positive_7. Offline tool code.
//
// Fold f holds out annotated bag f and the f-th of as many time blocks of negative_2's
// scans; the model trained on everything else scores the held-out bag (precision /
// recall, match 0.15 m, as attention-eval legs) and the held-out negative scans (false
// detections per scan). Scores are pooled over the folds (each candidate scored once, by
// the model that did not see it).
#include <cstdio>
#include <string>
#include <vector>

#include "core/people/leg_detector.hpp"
#include "drivers/replay/annotated_scans.hpp"

namespace att::train {

struct CvBag {
  std::string name;
  std::vector<drivers::replay::AnnotatedScan> frames;
};

/// The training rows with where each came from.
struct CvRows {
  std::vector<core::people::LegFeatures> x;
  std::vector<int> y;
  /// >= 0: index into the CvBag list (held out with it); -1: always trained on
  /// (labelled recordings); -2: negative_2 (held out by scan block).
  std::vector<int> bag;
  std::vector<long> neg_scan;  ///< negative_2 scan index of a -2 row, else -1
};

struct CvSettings {
  core::people::LegDetectorParams detector;
  core::people::LegTrainParams train;
  long negative_scans = 0;   ///< scans in negative_2 (the block split)
  double positive_radius_m = 0.15, ignore_radius_m = 0.3;
  std::string csv;           ///< out-of-fold rows (bag, label, features, score); "" = none
  std::vector<int> drop;     ///< features set to 0 in every row and candidate (an ablation)
};

/// Runs the folds and prints a JSON object on stdout (progress on stderr).
void leg_cross_validation(const CvSettings& s, const std::vector<CvBag>& bags, const CvRows& rows);

}  // namespace att::train
