#pragma once
// Range-image segmentation of a ToF frame into 3D clusters with oriented bounding boxes,
// and the choice of the shown-object candidate (paper IV-1).
//
// Frames: cluster points are in the ToF OPTICAL frame (z forward, x right, y down);
// odom_T_tof_optical maps them to odom (z up, floor at z = 0).
// Not thread-safe (one Segmenter per thread); no allocation after the first frame of a
// given size, except for the returned clusters' point lists.
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "core/showing/params.hpp"
#include "hal/types.hpp"

namespace att::core::showing {

/// Oriented bounding box from the principal axes of the cluster's points.
struct OrientedBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< box centre
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: unit axes, largest extent first
  Eigen::Vector3d extents_m = Eigen::Vector3d::Zero(); ///< full side lengths, descending
};

/// PCA box of a point set (robust: extents between the 2nd and 98th percentile).
OrientedBox fit_box(const std::vector<Eigen::Vector3f>& points);

struct Cluster {
  std::vector<Eigen::Vector3f> points;   ///< ToF optical frame
  std::vector<int> pixels;               ///< v * width + u of each point
  OrientedBox box;                       ///< ToF optical frame
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< ToF optical
  Eigen::Vector3d centroid_odom = Eigen::Vector3d::Zero();
  double range_m = 0;                    ///< centroid distance from the camera
  int u_min = 0, v_min = 0, u_max = 0, v_max = 0;  ///< pixel bounding box
  bool size_ok = false;                  ///< passed the size filter
};

/// Why a cluster was not chosen (for tests and the debug view).
enum class Reject { kNone, kSize, kDistance, kHeight, kNotInFront, kFewPixels };

class Segmenter {
 public:
  explicit Segmenter(SegmentParams p = {}) : p_(p) {}

  /// All clusters (front layers of depth segments) with >= min_cluster_pixels pixels
  /// nearer than max_distance_m and above the floor.
  const std::vector<Cluster>& segment(const hal::TofFrame& f, const Eigen::Isometry3d& odom_T_tof_optical);

  /// The closest cluster passing the size, height and in-front-of-the-person tests
  /// (index into the last segment() result), or nullopt. head_odom: the person's head.
  std::optional<std::size_t> select(const Eigen::Isometry3d& odom_T_tof_optical,
                                    const std::optional<Eigen::Vector3d>& head_odom) const;
  /// segment() then select().
  const Cluster* candidate(const hal::TofFrame& f, const Eigen::Isometry3d& odom_T_tof_optical,
                           const std::optional<Eigen::Vector3d>& head_odom);

  Reject why_rejected(std::size_t i, const Eigen::Isometry3d& odom_T_tof_optical,
                      const std::optional<Eigen::Vector3d>& head_odom) const;
  const std::vector<Cluster>& clusters() const { return clusters_; }
  const SegmentParams& params() const { return p_; }

 private:
  SegmentParams p_;
  std::vector<Eigen::Vector3f> xyz_;  // per pixel, optical frame
  std::vector<std::uint8_t> ok_;      // usable pixel
  std::vector<int> label_, sub_;
  std::vector<int> stack_, members_;
  std::vector<Cluster> clusters_;
};

}  // namespace att::core::showing
