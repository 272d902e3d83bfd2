#pragma once
// Hungarian method (Kuhn-Munkres, O(n^2 m) with potentials) for the rectangular linear
// assignment problem: minimise the total cost of a matching that assigns every row to a
// distinct column (rows <= cols) or every column to a distinct row (rows > cols).
//
// Entries >= kForbidden (or non-finite) are "not allowed": such pairs are never reported
// as assigned (the row gets -1), so callers put gated-out pairs there.
// Pure function; allocates its workspace (size (rows+1)*(cols+1)) per call unless the
// caller reuses a HungarianSolver.
#include <Eigen/Core>
#include <vector>

namespace att::core::tracking {

inline constexpr double kForbidden = 1e9;

class HungarianSolver {
 public:
  /// Returns assignment[row] = column or -1. cost: rows x cols, any shape (0 allowed).
  const std::vector<int>& solve(const Eigen::MatrixXd& cost);

 private:
  std::vector<double> u_, v_, minv_;
  std::vector<int> p_, way_, result_;
  std::vector<char> used_;
  Eigen::MatrixXd t_;
};

/// Convenience wrapper (allocates).
std::vector<int> hungarian(const Eigen::MatrixXd& cost);

/// Sum of cost over assigned pairs.
double assignment_cost(const Eigen::MatrixXd& cost, const std::vector<int>& assignment);

}  // namespace att::core::tracking
