#pragma once
// Leg detection in the low (24 cm) laser scan (paper Sec. III-A; method of Arras et al.,
// ICRA 2007, as used by Leigh et al., ICRA 2015): segment the scan at range jumps,
// describe each segment with geometric features (scan_segments.hpp), classify it with a
// random forest (OpenCV ml::RTrees) trained on hand-annotated real scans
// (`attention-train legs`, model shipped as config/models/legs.yaml).
//
// Output positions are segment centroids in the scan's frame (the annotations of the
// training data mark the same point). confidence = fraction of trees voting "leg".
//
// Thread-safety: detect() is const and may be called from several threads at once.
// It allocates a few small scratch vectors per call; no I/O after construction.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/people/detection.hpp"
#include "core/people/scan_segments.hpp"
#include "hal/types.hpp"

namespace att::core::people {

struct LegDetectorParams {
  /// Split segments where consecutive points are farther apart than this (m).
  /// The paper gives no value; 0.13 m is leg_tracker's (Leigh et al.) cluster distance.
  double segment_jump_m = 0.13;
  /// Segments with fewer points are never legs (leg_tracker: 3).
  int min_points = 3;
  /// Segments wider than this are never legs; two legs together are ~0.5 m (m).
  double max_width_m = 0.8;
  /// Beams farther than this are ignored (m); leg_tracker: 10 m.
  double max_range_m = 10.0;
  /// A segment is reported as a leg if the vote fraction is at least this. The paper
  /// gives none; 0.3 maximised F1 (with false detections on negative_2 still < 0.2 per
  /// scan) when a model trained on positives 1-4 was validated on positive_6
  /// (docs/eval/legs.md). positive_7 played no part in the choice.
  double confidence_threshold = 0.3;
  /// Position standard deviation reported in Detection::covariance_m2 (m).
  double position_sigma_m = 0.05;
};

/// A segment that passed the size pre-filter, with its features (what the classifier sees).
struct LegCandidate {
  Eigen::Vector2d centroid_m = Eigen::Vector2d::Zero();
  double width_m = 0.0;
  LegFeatures features{};
};

/// Class labels of the leg model. kTwoLegs: one segment that is a whole person's lower
/// body -- both legs touching (feet together, one leg just behind the other), or a coat
/// or skirt over both; the annotations of the real recordings mark such a cluster once,
/// like a leg. A model trained with kNotLeg / kLeg only (the feature-version-2 model
/// before the two-leg class) is still accepted: it never votes kTwoLegs.
enum LegClass : int { kNotLeg = 0, kLeg = 1, kTwoLegs = 2 };

/// Vote fractions of a segment: one leg, or both legs of a person in one segment.
struct LegVotes {
  double leg = 0.0;
  double two_legs = 0.0;
  /// "Part of a person": what the detection threshold applies to.
  double person() const { return leg + two_legs; }
  /// The segment is reported as both legs of one person (Detection::two_leg_segment).
  bool is_two_legs() const { return two_legs > leg; }
};

/// Segmentation + pre-filter + features; no model needed (used by training and eval).
void extract_leg_candidates(const LegDetectorParams& p, const hal::LaserScan& scan, std::vector<LegCandidate>& out);

/// Random forest settings for train_leg_model (deterministic for a given seed).
/// Defaults = the shipped model; chosen by validating positives 1-4 -> positive_6.
struct LegTrainParams {
  int trees = 30;
  int max_depth = 14;
  int min_sample_count = 10;
  int active_vars = 0;  ///< features tried per split; 0 = sqrt(feature count)
  /// Class prior of legs relative to non-legs (there are ~37 non-leg segments per leg).
  double positive_weight = 3.0;
  /// Class prior of two-leg segments relative to non-legs (labels kTwoLegs).
  double two_leg_weight = 3.0;
  std::uint64_t seed = 42;
};

class LegClassifier;  // opaque OpenCV model

class LegDetector {
 public:
  /// Loads the model (OpenCV FileStorage: .yaml/.xml, optionally .gz).
  /// Throws std::runtime_error naming the file if it cannot be read or has the wrong
  /// number of features.
  explicit LegDetector(LegDetectorParams p, const std::string& model_path);
  /// Uses an already trained model (see train_leg_model).
  LegDetector(LegDetectorParams p, std::shared_ptr<const LegClassifier> model);
  ~LegDetector();
  LegDetector(const LegDetector&) = default;
  LegDetector& operator=(const LegDetector&) = default;
  LegDetector(LegDetector&&) noexcept = default;
  LegDetector& operator=(LegDetector&&) noexcept = default;

  /// Legs in `scan`, positions in the scan frame, Kind::kLeg, confidence in [0, 1]
  /// (LegVotes::person); two_leg_segment set where the model votes kTwoLegs more than
  /// kLeg (the detection is then the centre of both legs).
  Detections detect(const hal::LaserScan& scan) const;
  /// Vote fraction "part of a person" (LegVotes::person) for each candidate (for
  /// evaluation sweeps over the threshold): detect() reports exactly the candidates
  /// scoring at least the threshold, at their centroids.
  void score(const std::vector<LegCandidate>& candidates, std::vector<double>& out) const;
  /// Both vote fractions of each candidate.
  void votes(const std::vector<LegCandidate>& candidates, std::vector<LegVotes>& out) const;
  /// True if the model has the two-leg class.
  bool has_two_leg_class() const;

  const LegDetectorParams& params() const { return params_; }
  const std::shared_ptr<const LegClassifier>& model() const { return model_; }

 private:
  LegDetectorParams params_;
  std::shared_ptr<const LegClassifier> model_;
};

/// Trains a random forest on feature rows with labels (LegClass: 0 = not a leg, 1 = leg,
/// 2 = two legs in one segment; class 2 is optional). Throws std::invalid_argument if
/// class 0 or classes 1-2 are missing.
std::shared_ptr<const LegClassifier> train_leg_model(const std::vector<LegFeatures>& features,
                                                     const std::vector<int>& labels, const LegTrainParams& tp);
/// Saves a model (format chosen by extension, as OpenCV FileStorage). Throws on failure.
void save_leg_model(const LegClassifier& model, const std::string& path);
/// Loads a model; throws std::runtime_error naming the file on failure.
std::shared_ptr<const LegClassifier> load_leg_model(const std::string& path);
/// Vote fractions computed by OpenCV itself (RTrees::getVotes); slow, for checking
/// that LegDetector::score agrees with OpenCV.
void opencv_votes(const LegClassifier& model, const std::vector<LegCandidate>& candidates, std::vector<double>& out);

}  // namespace att::core::people
