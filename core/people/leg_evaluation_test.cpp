#include "core/people/leg_evaluation.hpp"

#include <gtest/gtest.h>

namespace att::core::people {
namespace {

TEST(LegEvaluation, GreedyMatchIsOneToOneByDistance) {
  // d0 is close to both annotations; the closest pair wins, d1 takes the other.
  const std::vector<Eigen::Vector2d> det = {{0.0, 0.0}, {0.25, 0.0}, {5, 5}};
  const std::vector<Eigen::Vector2d> ann = {{0.05, 0.0}, {0.2, 0.0}};
  auto m = greedy_match(det, ann, 0.3);
  ASSERT_EQ(m.size(), 2u);
  std::sort(m.begin(), m.end());
  EXPECT_EQ(m[0], std::make_pair(0, 0));
  EXPECT_EQ(m[1], std::make_pair(1, 1));
  EXPECT_TRUE(greedy_match(det, ann, 0.01).empty());
}

TEST(LegEvaluation, LabelsWithAmbiguousBand) {
  const std::vector<Eigen::Vector2d> pts = {{0.1, 0}, {0.25, 0}, {1, 0}};
  const std::vector<Eigen::Vector2d> ann = {{0, 0}};
  EXPECT_EQ(label_points(pts, ann, 0.15, 0.3), (std::vector<int>{1, -1, 0}));
  EXPECT_EQ(label_points(pts, ann, 0.15, 0.0), (std::vector<int>{1, 0, 0}));
}

TEST(LegEvaluation, TwoLegSegmentLabels) {
  const std::vector<Eigen::Vector2d> ann = {{2.0, 0.0}, {3.0, 1.0}};
  // a 0.3 m wide annotated cluster (both legs), a 0.12 m leg, a wide segment far from any
  // annotation (a wall), and one in the ambiguous band
  const std::vector<Eigen::Vector2d> cen = {{2.02, 0.0}, {3.0, 1.02}, {5.0, 5.0}, {2.2, 0.0}};
  const std::vector<double> w = {0.30, 0.12, 0.50, 0.30};
  EXPECT_EQ(label_two_leg_segments(cen, w, ann, 0.15, 0.3, 0.25), (std::vector<int>{2, 1, 0, -1}));
  EXPECT_EQ(label_two_leg_segments(cen, w, ann, 0.15, 0.3, 0.0), (std::vector<int>{1, 1, 0, -1}));
}

TEST(LegEvaluation, PrecisionRecallAndAp) {
  // Two frames, three annotations. Scores: a true leg at 0.9, a false one at 0.8,
  // a true one at 0.6, a false one at 0.3; one annotation never detected.
  std::vector<ScoredFrame> f(2);
  f[0].annotations_m = {{1, 0}, {2, 0}};
  f[0].candidates_m = {{1.02, 0}, {3, 3}};
  f[0].scores = {0.9, 0.8};
  f[1].annotations_m = {{0, 1}};
  f[1].candidates_m = {{0, 1.05}, {4, 0}};
  f[1].scores = {0.6, 0.3};
  const PrPoint p = evaluate_at(f, 0.5, 0.15);
  EXPECT_EQ(p.tp, 2);
  EXPECT_EQ(p.fp, 1);
  EXPECT_EQ(p.fn, 1);
  EXPECT_DOUBLE_EQ(p.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.recall, 2.0 / 3.0);
  const PrCurve c = precision_recall_curve(f, 0.15);
  ASSERT_EQ(c.points.size(), 4u);
  // recall 1/3 at precision 1, then 2/3 at precision 2/3: AP = 1/3 * 1 + 1/3 * 2/3.
  EXPECT_NEAR(c.average_precision, 1.0 / 3.0 + 2.0 / 9.0, 1e-12);
  // A perfect detector has AP 1.
  for (auto& fr : f) fr.scores = {1.0, 0.0};
  f[0].candidates_m = {{1, 0}, {2, 0}};
  f[0].scores = {1.0, 1.0};
  f[1].scores = {1.0, 0.0};
  EXPECT_NEAR(precision_recall_curve(f, 0.15).average_precision, 1.0, 1e-12);
}

}  // namespace
}  // namespace att::core::people
