// The shipped leg model on real, held-out data (leg_tracker's positive_7, never trained
// on) and on the bag without people. Floors are the figures measured when the model
// was trained (docs/eval/legs.md) minus a margin, so a regression in segmentation,
// features, model loading or the bag reader fails here.
#include <gtest/gtest.h>

#include "core/people/leg_detector.hpp"
#include "core/people/leg_evaluation.hpp"
#include "drivers/replay/annotated_scans.hpp"

namespace att::core::people {
namespace {

const std::string kData = std::string(ATT_DATA_DIR) + "/laser/";
const std::string kModel = std::string(ATT_SOURCE_ROOT) + "/config/models/legs.yaml";

// Measured with the shipped model (docs/eval/legs.md), minus margin.
constexpr double kMinRecall015 = ATT_LEGS_MIN_RECALL;
constexpr double kMinPrecision015 = ATT_LEGS_MIN_PRECISION;
constexpr double kMinAp015 = ATT_LEGS_MIN_AP;
constexpr double kMaxFalsePerScan = ATT_LEGS_MAX_FALSE_PER_SCAN;

TEST(LegDetectorData, ShippedModelOnHeldOutPositive7) {
  const LegDetector det({}, kModel);
  const auto frames = drivers::replay::load_annotated_scans(kData + "positive_7_extracted.bag");
  ASSERT_EQ(frames.size(), 267u);
  std::vector<ScoredFrame> scored(frames.size());
  std::vector<LegCandidate> c;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    extract_leg_candidates(det.params(), frames[k].scan, c);
    for (const auto& x : c) scored[k].candidates_m.push_back(x.centroid_m);
    det.score(c, scored[k].scores);
    scored[k].annotations_m = frames[k].annotations_m;
    // detect() reports exactly the candidates at or above the threshold.
    std::size_t above = 0;
    for (double s : scored[k].scores) above += s >= det.params().confidence_threshold ? 1 : 0;
    ASSERT_EQ(det.detect(frames[k].scan).size(), above);
  }
  const PrPoint p = evaluate_at(scored, det.params().confidence_threshold, 0.15);
  EXPECT_GE(p.recall, kMinRecall015);
  EXPECT_GE(p.precision, kMinPrecision015);
  EXPECT_GE(precision_recall_curve(scored, 0.15).average_precision, kMinAp015);
}

// detect() has its own single-pass loop; on every real scan (768 beams, people and
// clutter) it must report exactly what extract_leg_candidates + score + threshold
// report, same positions and confidences.
TEST(LegDetectorData, DetectEqualsScoredCandidates) {
  const LegDetector det({}, kModel);
  std::vector<hal::LaserScan> scans = drivers::replay::load_scans(kData + "negative_2.bag");
  for (auto& f : drivers::replay::load_annotated_scans(kData + "positive_7_extracted.bag")) scans.push_back(f.scan);
  std::vector<LegCandidate> c;
  std::vector<double> sc;
  std::size_t total = 0, two = 0;
  for (const auto& s : scans) {
    extract_leg_candidates(det.params(), s, c);
    det.score(c, sc);
    std::vector<std::pair<Eigen::Vector2d, double>> expect;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (sc[i] >= det.params().confidence_threshold) expect.emplace_back(c[i].centroid_m, sc[i]);
    const Detections d = det.detect(s);
    ASSERT_EQ(d.size(), expect.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
      EXPECT_EQ(d[i].position_m, expect[i].first);
      EXPECT_EQ(d[i].confidence, expect[i].second);
    }
    total += d.size();
    for (const auto& x : d) two += x.two_leg_segment ? 1 : 0;
  }
  EXPECT_GT(total, 250u);
  // the shipped model has the two-leg class, and uses it on real scans
  EXPECT_EQ(det.has_two_leg_class(), ATT_LEGS_TWO_LEG_CLASS != 0);
  if (det.has_two_leg_class()) {
    EXPECT_GT(two, 20u);
  } else {
    EXPECT_EQ(two, 0u);
  }
}

TEST(LegDetectorData, FewFalseDetectionsWithoutPeople) {
  const LegDetector det({}, kModel);
  const auto scans = drivers::replay::load_scans(kData + "negative_2.bag", {"/rear_scan"});
  ASSERT_EQ(scans.size(), 435u);
  std::size_t n = 0;
  for (const auto& s : scans) {
    const auto d = det.detect(s);
    n += d.size();
    for (const auto& x : d) {
      EXPECT_GE(x.confidence, det.params().confidence_threshold);
      EXPECT_LE(x.confidence, 1.0);
      EXPECT_EQ(x.kind, Detection::Kind::kLeg);
    }
  }
  EXPECT_LE(static_cast<double>(n) / static_cast<double>(scans.size()), kMaxFalsePerScan);
}

}  // namespace
}  // namespace att::core::people
