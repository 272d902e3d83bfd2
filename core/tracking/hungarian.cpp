#include "core/tracking/hungarian.hpp"

#include <cmath>
#include <limits>

namespace att::core::tracking {

const std::vector<int>& HungarianSolver::solve(const Eigen::MatrixXd& cost_in) {
  const int rows = static_cast<int>(cost_in.rows());
  const int cols = static_cast<int>(cost_in.cols());
  result_.assign(static_cast<std::size_t>(rows), -1);
  if (rows == 0 || cols == 0) return result_;
  // The potential-based algorithm needs n <= m: transpose if there are more rows.
  const bool transposed = rows > cols;
  const Eigen::MatrixXd* a = &cost_in;
  if (transposed) {
    t_ = cost_in.transpose();
    a = &t_;
  }
  const int n = static_cast<int>(a->rows());
  const int m = static_cast<int>(a->cols());
  // Clamp forbidden / non-finite entries to a large finite value so the maths stays
  // finite; they are filtered out of the result afterwards.
  auto c = [&](int i, int j) {
    const double x = (*a)(i, j);
    return (std::isfinite(x) && x < kForbidden) ? x : kForbidden;
  };
  const double inf = std::numeric_limits<double>::infinity();
  u_.assign(static_cast<std::size_t>(n + 1), 0.0);
  v_.assign(static_cast<std::size_t>(m + 1), 0.0);
  p_.assign(static_cast<std::size_t>(m + 1), 0);    // p[j]: row (1-based) matched to column j
  way_.assign(static_cast<std::size_t>(m + 1), 0);
  for (int i = 1; i <= n; ++i) {
    p_[0] = i;
    int j0 = 0;
    minv_.assign(static_cast<std::size_t>(m + 1), inf);
    used_.assign(static_cast<std::size_t>(m + 1), 0);
    do {
      used_[j0] = 1;
      const int i0 = p_[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used_[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u_[i0] - v_[j];
        if (cur < minv_[j]) {
          minv_[j] = cur;
          way_[j] = j0;
        }
        if (minv_[j] < delta) {
          delta = minv_[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used_[j]) {
          u_[p_[j]] += delta;
          v_[j] -= delta;
        } else {
          minv_[j] -= delta;
        }
      }
      j0 = j1;
    } while (p_[j0] != 0);
    do {
      const int j1 = way_[j0];
      p_[j0] = p_[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= m; ++j) {
    if (p_[j] == 0) continue;
    const int i = p_[j] - 1;
    const int jj = j - 1;
    if (c(i, jj) >= kForbidden) continue;
    if (transposed) result_[static_cast<std::size_t>(jj)] = i;
    else result_[static_cast<std::size_t>(i)] = jj;
  }
  return result_;
}

std::vector<int> hungarian(const Eigen::MatrixXd& cost) {
  HungarianSolver s;
  return s.solve(cost);
}

double assignment_cost(const Eigen::MatrixXd& cost, const std::vector<int>& assignment) {
  double sum = 0;
  for (std::size_t i = 0; i < assignment.size(); ++i)
    if (assignment[i] >= 0) sum += cost(static_cast<Eigen::Index>(i), assignment[i]);
  return sum;
}

}  // namespace att::core::tracking
