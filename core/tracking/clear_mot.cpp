#include "core/tracking/clear_mot.hpp"

#include "core/tracking/hungarian.hpp"

namespace att::core::tracking {

void ClearMot::add_frame(const std::vector<MotObject>& gt, const std::vector<MotObject>& hyp) {
  ++r_.frames;
  r_.ground_truth += static_cast<std::int64_t>(gt.size());
  std::vector<int> gt_match(gt.size(), -1);
  std::vector<char> hyp_used(hyp.size(), 0);
  std::map<std::int64_t, std::int64_t> now;
  // 1. keep last frame's correspondences that are still valid
  for (std::size_t g = 0; g < gt.size(); ++g) {
    auto it = current_.find(gt[g].id);
    if (it == current_.end()) continue;
    for (std::size_t h = 0; h < hyp.size(); ++h) {
      if (hyp_used[h] || hyp[h].id != it->second) continue;
      const double d = (gt[g].position_m - hyp[h].position_m).norm();
      if (d <= threshold_m_) {
        gt_match[g] = static_cast<int>(h);
        hyp_used[h] = 1;
        dist_sum_ += d;
        ++r_.matches;
        now[gt[g].id] = hyp[h].id;
      }
      break;
    }
  }
  // 2. optimal matching of the rest
  std::vector<std::size_t> gi, hi;
  for (std::size_t g = 0; g < gt.size(); ++g)
    if (gt_match[g] < 0) gi.push_back(g);
  for (std::size_t h = 0; h < hyp.size(); ++h)
    if (!hyp_used[h]) hi.push_back(h);
  if (!gi.empty() && !hi.empty()) {
    Eigen::MatrixXd cost(static_cast<Eigen::Index>(gi.size()), static_cast<Eigen::Index>(hi.size()));
    for (std::size_t a = 0; a < gi.size(); ++a)
      for (std::size_t b = 0; b < hi.size(); ++b) {
        const double d = (gt[gi[a]].position_m - hyp[hi[b]].position_m).norm();
        cost(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = d <= threshold_m_ ? d : kForbidden;
      }
    const std::vector<int> asg = hungarian(cost);
    for (std::size_t a = 0; a < gi.size(); ++a) {
      if (asg[a] < 0) continue;
      const std::size_t g = gi[a];
      const std::size_t h = hi[static_cast<std::size_t>(asg[a])];
      gt_match[g] = static_cast<int>(h);
      hyp_used[h] = 1;
      dist_sum_ += cost(static_cast<Eigen::Index>(a), asg[a]);
      ++r_.matches;
      auto it = last_.find(gt[g].id);
      if (it != last_.end() && it->second != hyp[h].id) ++r_.id_switches;
      now[gt[g].id] = hyp[h].id;
    }
  }
  for (std::size_t g = 0; g < gt.size(); ++g)
    if (gt_match[g] < 0) ++r_.misses;
  for (std::size_t h = 0; h < hyp.size(); ++h)
    if (!hyp_used[h]) ++r_.false_positives;
  for (const auto& [g, h] : now) last_[g] = h;
  current_ = std::move(now);
}

ClearMotResult ClearMot::result() const {
  ClearMotResult r = r_;
  r.motp_m = r.matches ? dist_sum_ / static_cast<double>(r.matches) : 0.0;
  r.mota = r.ground_truth
               ? 1.0 - static_cast<double>(r.misses + r.false_positives + r.id_switches) / static_cast<double>(r.ground_truth)
               : 0.0;
  return r;
}

}  // namespace att::core::tracking
