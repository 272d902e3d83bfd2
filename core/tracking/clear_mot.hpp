#pragma once
// CLEAR-MOT metrics (Bernardin & Stiefelhagen 2008), as used for 2D laser person tracking
// by Leigh et al. (ICRA 2015): per frame, ground-truth objects and hypotheses are matched
// within a distance threshold (0.75 m there). Correspondences of the previous frame are
// kept while still within the threshold; the remaining objects are matched optimally
// (Hungarian on distance). A ground-truth object matched to a different hypothesis than
// the last one it was matched to is an identity switch (mismatch).
//   MOTA = 1 - (misses + false positives + id switches) / ground-truth objects
//   MOTP = mean distance of matched pairs (metres; lower is better)
// Pure, single-threaded.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <vector>

namespace att::core::tracking {

struct MotObject {
  std::int64_t id = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
};

struct ClearMotResult {
  double mota = 0.0;
  double motp_m = 0.0;       ///< NaN-free: 0 if there were no matches
  std::int64_t id_switches = 0;
  std::int64_t misses = 0;
  std::int64_t false_positives = 0;
  std::int64_t matches = 0;
  std::int64_t ground_truth = 0;  ///< total ground-truth objects over all frames
  std::int64_t frames = 0;
};

class ClearMot {
 public:
  explicit ClearMot(double match_distance_m = 0.75) : threshold_m_(match_distance_m) {}
  /// One frame: all ground-truth objects and all hypotheses present at that instant.
  void add_frame(const std::vector<MotObject>& ground_truth, const std::vector<MotObject>& hypotheses);
  ClearMotResult result() const;
  double match_distance_m() const { return threshold_m_; }

 private:
  double threshold_m_;
  std::map<std::int64_t, std::int64_t> current_;  ///< gt id -> hyp id matched in the previous frame
  std::map<std::int64_t, std::int64_t> last_;     ///< gt id -> hyp id of its most recent match ever
  ClearMotResult r_;
  double dist_sum_ = 0.0;
};

}  // namespace att::core::tracking
