#include "core/people/leg_evaluation.hpp"

#include <algorithm>
#include <limits>
#include <tuple>

namespace att::core::people {

std::vector<std::pair<int, int>> greedy_match(const std::vector<Eigen::Vector2d>& det,
                                              const std::vector<Eigen::Vector2d>& ann, double max_dist_m) {
  std::vector<std::tuple<double, int, int>> pairs;
  const double d2max = max_dist_m * max_dist_m;
  for (int i = 0; i < static_cast<int>(det.size()); ++i)
    for (int j = 0; j < static_cast<int>(ann.size()); ++j) {
      const double d2 = (det[static_cast<std::size_t>(i)] - ann[static_cast<std::size_t>(j)]).squaredNorm();
      if (d2 <= d2max) pairs.emplace_back(d2, i, j);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> du(det.size(), false), au(ann.size(), false);
  std::vector<std::pair<int, int>> out;
  for (const auto& [d2, i, j] : pairs) {
    if (du[static_cast<std::size_t>(i)] || au[static_cast<std::size_t>(j)]) continue;
    du[static_cast<std::size_t>(i)] = au[static_cast<std::size_t>(j)] = true;
    out.emplace_back(i, j);
  }
  return out;
}

std::vector<int> label_points(const std::vector<Eigen::Vector2d>& pts, const std::vector<Eigen::Vector2d>& ann,
                              double positive_radius_m, double ignore_radius_m) {
  std::vector<int> out(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& a : ann) best = std::min(best, (pts[i] - a).norm());
    out[i] = best <= positive_radius_m ? 1 : (best <= ignore_radius_m ? -1 : 0);
  }
  return out;
}

std::vector<int> label_two_leg_segments(const std::vector<Eigen::Vector2d>& centroids,
                                        const std::vector<double>& widths_m, const std::vector<Eigen::Vector2d>& ann,
                                        double positive_radius_m, double ignore_radius_m, double two_leg_min_width_m) {
  std::vector<int> out = label_points(centroids, ann, positive_radius_m, ignore_radius_m);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (out[i] == 1 && two_leg_min_width_m > 0 && widths_m[i] >= two_leg_min_width_m) out[i] = 2;
  return out;
}

PrPoint evaluate_at(const std::vector<ScoredFrame>& frames, double threshold, double max_dist_m) {
  PrPoint p;
  p.threshold = threshold;
  std::vector<Eigen::Vector2d> det;
  for (const auto& f : frames) {
    det.clear();
    for (std::size_t i = 0; i < f.candidates_m.size(); ++i)
      if (f.scores[i] >= threshold) det.push_back(f.candidates_m[i]);
    const auto m = greedy_match(det, f.annotations_m, max_dist_m);
    p.tp += static_cast<long>(m.size());
    p.fp += static_cast<long>(det.size() - m.size());
    p.fn += static_cast<long>(f.annotations_m.size() - m.size());
  }
  p.precision = p.tp + p.fp > 0 ? static_cast<double>(p.tp) / static_cast<double>(p.tp + p.fp) : 1.0;
  p.recall = p.tp + p.fn > 0 ? static_cast<double>(p.tp) / static_cast<double>(p.tp + p.fn) : 0.0;
  return p;
}

PrCurve precision_recall_curve(const std::vector<ScoredFrame>& frames, double max_dist_m) {
  std::vector<double> thr;
  for (const auto& f : frames) thr.insert(thr.end(), f.scores.begin(), f.scores.end());
  std::sort(thr.begin(), thr.end(), std::greater<>());
  thr.erase(std::unique(thr.begin(), thr.end()), thr.end());
  PrCurve c;
  for (double t : thr) c.points.push_back(evaluate_at(frames, t, max_dist_m));
  // All-point interpolation: precision at recall r = max precision at recall >= r.
  double ap = 0, prev_recall = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    double pmax = 0;
    for (std::size_t k = i; k < c.points.size(); ++k) pmax = std::max(pmax, c.points[k].precision);
    ap += std::max(0.0, c.points[i].recall - prev_recall) * pmax;
    prev_recall = std::max(prev_recall, c.points[i].recall);
  }
  c.average_precision = ap;
  return c;
}

}  // namespace att::core::people
