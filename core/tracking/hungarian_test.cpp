#include "core/tracking/hungarian.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

using namespace att::core::tracking;

namespace {
// Brute force over all injective maps of the smaller side into the larger one.
double brute_force(const Eigen::MatrixXd& c) {
  const bool tr = c.rows() > c.cols();
  const Eigen::MatrixXd a = tr ? Eigen::MatrixXd(c.transpose()) : c;
  std::vector<int> cols(static_cast<std::size_t>(a.cols()));
  std::iota(cols.begin(), cols.end(), 0);
  double best = 1e300;
  do {
    double s = 0;
    for (Eigen::Index i = 0; i < a.rows(); ++i) s += a(i, cols[static_cast<std::size_t>(i)]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}
}  // namespace

TEST(Hungarian, Classic3x3) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  const auto a = hungarian(c);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0], 1);
  EXPECT_EQ(a[1], 0);
  EXPECT_EQ(a[2], 2);
  EXPECT_DOUBLE_EQ(assignment_cost(c, a), 5.0);
}

TEST(Hungarian, EmptyAndDegenerate) {
  EXPECT_TRUE(hungarian(Eigen::MatrixXd(0, 3)).empty());
  const auto a = hungarian(Eigen::MatrixXd(2, 0));
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0], -1);
  EXPECT_EQ(a[1], -1);
}

TEST(Hungarian, MatchesBruteForceOnRandomRectangularProblems) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, 10);
  HungarianSolver solver;  // reused: also checks the workspace reuse
  for (int trial = 0; trial < 300; ++trial) {
    const int r = 1 + trial % 6, c = 1 + (trial / 6) % 6;
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = u(rng);
    const auto& a = solver.solve(m);
    // a valid, injective assignment of min(r, c) pairs
    std::vector<int> seen;
    int assigned = 0;
    for (int x : a)
      if (x >= 0) {
        ++assigned;
        seen.push_back(x);
      }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end());
    EXPECT_EQ(assigned, std::min(r, c));
    EXPECT_NEAR(assignment_cost(m, a), brute_force(m), 1e-9) << r << "x" << c;
  }
}

TEST(Hungarian, ForbiddenPairsAreNeverAssigned) {
  Eigen::MatrixXd c(2, 2);
  c << 1, kForbidden,  //
      kForbidden, kForbidden;
  const auto a = hungarian(c);
  EXPECT_EQ(a[0], 0);
  EXPECT_EQ(a[1], -1);
  Eigen::MatrixXd inf(1, 2);
  inf << std::numeric_limits<double>::infinity(), 3.0;
  EXPECT_EQ(hungarian(inf)[0], 1);
}

TEST(Hungarian, PrefersGlobalOptimumOverGreedy) {
  // greedy would take (0,0)=1 then (1,1)=10: total 11; optimum is 2 + 3 = 5
  Eigen::MatrixXd c(2, 2);
  c << 1, 2,  //
      3, 10;
  const auto a = hungarian(c);
  EXPECT_EQ(a[0], 1);
  EXPECT_EQ(a[1], 0);
}
