#include "core/people/leg_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "core/people/synthetic_scan.hpp"

namespace att::core::people {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Random rooms: walls and boxes (negatives) plus leg-sized circles (positives).
synth::World random_world(std::mt19937& rng, std::vector<Eigen::Vector2d>& legs) {
  std::uniform_real_distribution<double> u(0, 1);
  synth::World w;
  const double wall = 3 + 4 * u(rng);
  w.lines.push_back({{wall, -8}, {wall, 8}});
  w.lines.push_back({{-8, wall * 0.8}, {8, wall * 0.8}});
  for (int k = 0; k < 2; ++k) {  // boxes, 0.2-1 m
    const Eigen::Vector2d c(1 + 2 * u(rng), -2 + 4 * u(rng));
    const double h = 0.1 + 0.4 * u(rng);
    w.lines.push_back({c + Eigen::Vector2d(-h, -h), c + Eigen::Vector2d(-h, h)});
    w.lines.push_back({c + Eigen::Vector2d(-h, h), c + Eigen::Vector2d(h, h)});
  }
  for (int k = 0; k < 3; ++k) {
    const double r = 0.5 + 3.5 * u(rng), a = -2 + 4 * u(rng);
    const Eigen::Vector2d c(r * std::cos(a), r * std::sin(a));
    w.circles.push_back({c, 0.05 + 0.04 * u(rng)});
    legs.push_back(c);
  }
  return w;
}

void collect(const LegDetectorParams& p, int scans, unsigned seed, std::vector<LegFeatures>& x, std::vector<int>& y) {
  std::mt19937 rng(seed);
  std::vector<LegCandidate> c;
  for (int i = 0; i < scans; ++i) {
    std::vector<Eigen::Vector2d> legs;
    const auto w = random_world(rng, legs);
    extract_leg_candidates(p, synth::render_utm30(w, 0.01, seed * 1000 + static_cast<unsigned>(i)), c);
    for (const auto& cand : c) {
      bool pos = false;
      for (const auto& l : legs) pos = pos || (cand.centroid_m - l).norm() < 0.15;
      x.push_back(cand.features);
      y.push_back(pos ? 1 : 0);
    }
  }
}

TEST(LegDetector, ModelTrainedAtTestTimeSeparatesLegsFromWalls) {
  LegDetectorParams p;
  std::vector<LegFeatures> x;
  std::vector<int> y;
  collect(p, 60, 7, x, y);
  LegTrainParams tp;
  tp.trees = 20;
  const auto model = train_leg_model(x, y, tp);
  const LegDetector det(p, model);

  // A scene not seen in training: one wall and two legs.
  synth::World w;
  w.lines.push_back({{4, -6}, {4, 6}});
  w.circles.push_back({{1.8, 0.15}, 0.06});
  w.circles.push_back({{1.8, -0.15}, 0.06});
  const auto d = det.detect(synth::render_utm30(w, 0.01, 99));
  ASSERT_EQ(d.size(), 2u);
  for (const auto& leg : d) {
    EXPECT_EQ(leg.kind, Detection::Kind::kLeg);
    EXPECT_NEAR(leg.position_m.x(), 1.78, 0.05);
    EXPECT_NEAR(std::abs(leg.position_m.y()), 0.15, 0.05);
    EXPECT_GE(leg.confidence, p.confidence_threshold);
    EXPECT_LE(leg.confidence, 1.0);
  }
  // Walls only: nothing.
  synth::World walls;
  walls.lines.push_back({{4, -6}, {4, 6}});
  walls.lines.push_back({{-6, 2.5}, {6, 2.5}});
  EXPECT_TRUE(det.detect(synth::render_utm30(walls, 0.01, 5)).empty());
}

TEST(LegDetector, TrainingIsDeterministic) {
  LegDetectorParams p;
  std::vector<LegFeatures> x;
  std::vector<int> y;
  collect(p, 20, 3, x, y);
  LegTrainParams tp;
  tp.trees = 10;
  const LegDetector a(p, train_leg_model(x, y, tp));
  const LegDetector b(p, train_leg_model(x, y, tp));
  std::vector<LegCandidate> c;
  std::vector<double> sa, sb;
  std::mt19937 rng(11);
  std::vector<Eigen::Vector2d> legs;
  extract_leg_candidates(p, synth::render_utm30(random_world(rng, legs), 0.01, 4), c);
  a.score(c, sa);
  b.score(c, sb);
  ASSERT_FALSE(sa.empty());
  EXPECT_EQ(sa, sb);
}

TEST(LegDetector, FastVotesEqualOpenCvVotes) {
  LegDetectorParams p;
  std::vector<LegFeatures> x;
  std::vector<int> y;
  collect(p, 30, 5, x, y);
  LegTrainParams tp;
  tp.trees = 15;
  tp.positive_weight = 3.0;
  const auto model = train_leg_model(x, y, tp);
  const LegDetector det(p, model);
  std::vector<LegCandidate> c;
  std::mt19937 rng(21);
  std::size_t checked = 0;
  int mixed = 0;
  for (int k = 0; k < 25; ++k) {
    std::vector<Eigen::Vector2d> legs;
    extract_leg_candidates(p, synth::render_utm30(random_world(rng, legs), 0.01, 100 + static_cast<unsigned>(k)), c);
    std::vector<double> fast, ref;
    det.score(c, fast);
    opencv_votes(*model, c, ref);
    ASSERT_EQ(fast.size(), ref.size());
    for (std::size_t i = 0; i < fast.size(); ++i) {
      EXPECT_DOUBLE_EQ(fast[i], ref[i]) << "scan " << k << " segment " << i;
      mixed += (fast[i] > 0 && fast[i] < 1) ? 1 : 0;
    }
    checked += fast.size();
  }
  EXPECT_GT(checked, 50u);
  EXPECT_GT(mixed, 0);  // some split votes, so the comparison is not trivially 0/1
}

// The two-leg class: pairs of touching legs (one segment, ~0.26 m wide) are labelled
// kTwoLegs, single legs kLeg; a model trained on them reports a touching pair as one
// detection flagged two_leg_segment at the pair's centre, and a lone leg as a leg.
TEST(LegDetector, TwoLegClassReportsATouchingPairAsOnePerson) {
  LegDetectorParams p;
  std::vector<LegFeatures> x;
  std::vector<int> y;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<LegCandidate> c;
  for (int i = 0; i < 80; ++i) {
    synth::World w;
    w.lines.push_back({{6, -8}, {6, 8}});
    const double r = 1.2 + 2.0 * u(rng), a = -1 + 2 * u(rng), rad = 0.055 + 0.02 * u(rng);
    const Eigen::Vector2d centre(r * std::cos(a), r * std::sin(a)), side(-std::sin(a), std::cos(a));
    w.circles.push_back({centre + side * rad, rad});  // touching pair
    w.circles.push_back({centre - side * rad, rad});
    const Eigen::Vector2d lone(r * std::cos(a + 0.6), r * std::sin(a + 0.6));
    w.circles.push_back({lone, rad});
    extract_leg_candidates(p, synth::render_utm30(w, 0.005, 500 + static_cast<unsigned>(i)), c);
    for (const auto& cand : c) {
      int label = 0;
      if ((cand.centroid_m - lone).norm() < 0.15) label = kLeg;
      if ((cand.centroid_m - centre).norm() < 0.15) label = cand.width_m >= 0.15 ? kTwoLegs : -1;
      if (label < 0) continue;
      x.push_back(cand.features);
      y.push_back(label);
    }
  }
  int twos = 0;
  for (int l : y) twos += l == kTwoLegs ? 1 : 0;
  ASSERT_GT(twos, 40);
  LegTrainParams tp;
  tp.trees = 20;
  const LegDetector det(p, train_leg_model(x, y, tp));
  EXPECT_TRUE(det.has_two_leg_class());
  synth::World w;
  w.lines.push_back({{6, -8}, {6, 8}});
  w.circles.push_back({{2.0, 0.065}, 0.065});
  w.circles.push_back({{2.0, -0.065}, 0.065});
  w.circles.push_back({{2.2, 1.4}, 0.065});
  const auto d = det.detect(synth::render_utm30(w, 0.005, 9999));
  int pair = 0, lone = 0;
  for (const auto& leg : d) {
    if ((leg.position_m - Eigen::Vector2d(1.95, 0.0)).norm() < 0.08) {
      ++pair;
      EXPECT_TRUE(leg.two_leg_segment);
    } else if ((leg.position_m - Eigen::Vector2d(2.2, 1.4)).norm() < 0.15) {
      ++lone;
      EXPECT_FALSE(leg.two_leg_segment);
    }
  }
  EXPECT_EQ(pair, 1);
  EXPECT_EQ(lone, 1);
  // a two-class model never reports a two-leg segment
  std::vector<LegFeatures> x2;
  std::vector<int> y2;
  collect(p, 20, 3, x2, y2);
  tp.trees = 10;
  const LegDetector two_class(p, train_leg_model(x2, y2, tp));
  EXPECT_FALSE(two_class.has_two_leg_class());
  for (const auto& leg : two_class.detect(synth::render_utm30(w, 0.005, 9999))) EXPECT_FALSE(leg.two_leg_segment);
}

TEST(LegDetector, TrainingNeedsBothClasses) {
  std::vector<LegFeatures> x(4);
  std::vector<int> y(4, 0);
  EXPECT_THROW(train_leg_model(x, y, {}), std::invalid_argument);
}

TEST(LegDetector, MissingModelFileIsAClearError) {
  try {
    LegDetector d({}, "/nonexistent/legs.yaml");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/legs.yaml"), std::string::npos);
  }
}

TEST(LegDetector, PrefilterDropsSmallAndWideSegments) {
  LegDetectorParams p;
  synth::World w;
  w.lines.push_back({{2, -1}, {2, 1}});         // 2 m wide: dropped
  w.circles.push_back({{1.5, 1.5}, 0.06});      // kept
  std::vector<LegCandidate> c;
  extract_leg_candidates(p, synth::render_utm30(w, 0.0), c);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].centroid_m.norm(), std::sqrt(4.5) - 0.04, 0.03);
  (void)kPi;
}

}  // namespace
}  // namespace att::core::people

namespace att::core::people {
namespace {

// A boosted model as tools/train/legs_gbm.py writes it: two trees of one split each.
// Tree 1 splits on the width (feature 5) at 0.2 m, tree 2 on the range (13) at 3 m;
// P(leg) = sigmoid(baseline + leaves).
std::string write_gbm(const std::string& name, int feature_count) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream f(path);
  f << "%YAML:1.0\n---\nleg_gbm:\n   feature_version: " << kLegFeatureVersion << "\n   feature_count: " << feature_count
    << "\n   baseline: -1.0\n   roots: [0, 3]\n   feature: [5, -1, -1, 13, -1, -1]\n   left: [1, -1, -1, 4, -1, -1]\n"
       "   right: [2, -1, -1, 5, -1, -1]\n   threshold: [0.2, 0, 0, 3.0, 0, 0]\n   value: [0, 2.0, -3.0, 0, 0.5, -0.5]\n";
  return path;
}

TEST(LegDetector, BoostedModelWalksItsTrees) {
  const auto model = load_leg_model(write_gbm("legs_gbm.yaml", kLegFeatureCount));
  LegDetector d({}, model);
  EXPECT_FALSE(d.has_two_leg_class());
  std::vector<LegCandidate> c(3);
  c[0].features[kFeatWidth] = 0.1f;  // left, left: -1 + 2 + 0.5
  c[0].features[kFeatRange] = 1.0f;
  c[1].features[kFeatWidth] = 0.1f;  // left, right: -1 + 2 - 0.5
  c[1].features[kFeatRange] = 5.0f;
  c[2].features[kFeatWidth] = 0.5f;  // right, left: -1 - 3 + 0.5
  c[2].features[kFeatRange] = 1.0f;
  std::vector<double> s;
  d.score(c, s);
  auto sig = [](double r) { return 1.0 / (1.0 + std::exp(-r)); };
  EXPECT_NEAR(s[0], sig(1.5), 1e-12);
  EXPECT_NEAR(s[1], sig(0.5), 1e-12);
  EXPECT_NEAR(s[2], sig(-3.5), 1e-12);
  std::vector<double> ref;
  EXPECT_THROW(opencv_votes(*model, c, ref), std::invalid_argument);
  EXPECT_THROW(save_leg_model(*model, ::testing::TempDir() + "x.yaml"), std::runtime_error);
}

TEST(LegDetector, BoostedModelOfAnotherFeatureSetIsAClearError) {
  const std::string path = write_gbm("legs_gbm_bad.yaml", kLegFeatureCount - 1);
  try {
    load_leg_model(path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("features"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace att::core::people
