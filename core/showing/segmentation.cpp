#include "core/showing/segmentation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace att::core::showing {

OrientedBox fit_box(const std::vector<Eigen::Vector3f>& points) {
  OrientedBox b;
  const std::size_t n = points.size();
  if (n == 0) return b;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p.cast<double>();
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  // Eigen sorts ascending; we want the largest axis first.
  Eigen::Matrix3d axes;
  for (int k = 0; k < 3; ++k) axes.col(k) = es.eigenvectors().col(2 - k);
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
  // Robust extents: 2nd..98th percentile along each axis (flying pixels at edges).
  std::vector<double> proj(n);
  Eigen::Vector3d lo, hi;
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < n; ++i) proj[i] = axes.col(k).dot(points[i].cast<double>() - mean);
    const std::size_t i_lo = n / 50, i_hi = n - 1 - n / 50;
    std::nth_element(proj.begin(), proj.begin() + static_cast<long>(i_lo), proj.end());
    lo[k] = proj[i_lo];
    std::nth_element(proj.begin(), proj.begin() + static_cast<long>(i_hi), proj.end());
    hi[k] = proj[i_hi];
  }
  Eigen::Vector3d ext = hi - lo;
  // Keep "largest first" after the robust trimming too.
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int c) { return ext[a] > ext[c]; });
  Eigen::Matrix3d axes_sorted;
  Eigen::Vector3d ext_sorted, mid;
  for (int k = 0; k < 3; ++k) {
    axes_sorted.col(k) = axes.col(order[static_cast<std::size_t>(k)]);
    ext_sorted[k] = ext[order[static_cast<std::size_t>(k)]];
    mid[k] = 0.5 * (lo[order[static_cast<std::size_t>(k)]] + hi[order[static_cast<std::size_t>(k)]]);
  }
  if (axes_sorted.determinant() < 0) axes_sorted.col(2) = -axes_sorted.col(2), mid[2] = -mid[2];
  b.axes = axes_sorted;
  b.extents_m = ext_sorted;
  b.centre = mean + axes_sorted * mid;
  return b;
}

const std::vector<Cluster>& Segmenter::segment(const hal::TofFrame& f, const Eigen::Isometry3d& odom_T_tof) {
  const int w = f.intrinsics.width, h = f.intrinsics.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  clusters_.clear();
  if (w <= 0 || h <= 0 || f.depth_m.size() < n || f.intrinsics.fx <= 0 || f.intrinsics.fy <= 0) return clusters_;
  xyz_.resize(n);
  ok_.assign(n, 0);
  label_.assign(n, -1);
  sub_.assign(n, -1);
  const double fx = f.intrinsics.fx, fy = f.intrinsics.fy, cx = f.intrinsics.cx, cy = f.intrinsics.cy;
  const Eigen::Matrix3f R = odom_T_tof.linear().cast<float>();
  const Eigen::Vector3f t = odom_T_tof.translation().cast<float>();
  const float zmax = static_cast<float>(p_.max_distance_m);
  const float floor_z = static_cast<float>(p_.floor_margin_m);
  // Back-project; drop invalid, too far (paper: neglect clusters farther than 2 m) and floor.
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const float z = f.depth_m[i];
      if (!(z > 0.f) || z > zmax) continue;  // also rejects NaN
      const Eigen::Vector3f p(static_cast<float>((u - cx) / fx) * z, static_cast<float>((v - cy) / fy) * z, z);
      xyz_[i] = p;
      const float z_odom = R.row(2).dot(p) + t.z();
      if (z_odom < floor_z) continue;
      ok_[i] = 1;
    }
  }
  const float a = static_cast<float>(p_.edge_threshold_m), b = static_cast<float>(p_.edge_threshold_per_m);
  auto joins = [&](std::size_t i, std::size_t j) {
    const float zi = xyz_[i].z(), zj = xyz_[j].z();
    return std::abs(zi - zj) < a + b * std::min(zi, zj);
  };
  // Pass 1: depth segments (4-connected region growing on depth discontinuities).
  int n_seg = 0;
  for (std::size_t s = 0; s < n; ++s) {
    if (!ok_[s] || label_[s] >= 0) continue;
    const int id = n_seg++;
    members_.clear();
    stack_.clear();
    stack_.push_back(static_cast<int>(s));
    label_[s] = id;
    while (!stack_.empty()) {
      const std::size_t i = static_cast<std::size_t>(stack_.back());
      stack_.pop_back();
      members_.push_back(static_cast<int>(i));
      const int u = static_cast<int>(i % w), v = static_cast<int>(i / w);
      const int nb[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[0] >= w || q[1] < 0 || q[1] >= h) continue;
        const std::size_t j = static_cast<std::size_t>(q[1]) * w + q[0];
        if (!ok_[j] || label_[j] >= 0 || !joins(i, j)) continue;
        label_[j] = id;
        stack_.push_back(static_cast<int>(j));
      }
    }
    if (static_cast<int>(members_.size()) < p_.min_cluster_pixels) continue;
    // Pass 2: the segment's front layer (the object held out in front of the body is the
    // nearest part of the person's segment when the arm connects them).
    std::vector<float> zs;
    zs.reserve(members_.size());
    for (int i : members_) zs.push_back(xyz_[static_cast<std::size_t>(i)].z());
    const std::size_t k = zs.size() / 100;  // 1st percentile: robust to flying pixels
    std::nth_element(zs.begin(), zs.begin() + static_cast<long>(k), zs.end());
    const float layer_far = zs[k] + static_cast<float>(p_.layer_depth_m);
    // Connected parts of the layer (within this segment).
    for (int seed : members_) {
      const std::size_t s2 = static_cast<std::size_t>(seed);
      if (sub_[s2] >= 0 || xyz_[s2].z() > layer_far) continue;
      Cluster c;
      stack_.clear();
      stack_.push_back(seed);
      sub_[s2] = 1;
      c.u_min = w, c.v_min = h, c.u_max = -1, c.v_max = -1;
      while (!stack_.empty()) {
        const std::size_t i = static_cast<std::size_t>(stack_.back());
        stack_.pop_back();
        c.points.push_back(xyz_[i]);
        c.pixels.push_back(static_cast<int>(i));
        const int u = static_cast<int>(i % w), v = static_cast<int>(i / w);
        c.u_min = std::min(c.u_min, u), c.u_max = std::max(c.u_max, u);
        c.v_min = std::min(c.v_min, v), c.v_max = std::max(c.v_max, v);
        const int nb[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
        for (const auto& q : nb) {
          if (q[0] < 0 || q[0] >= w || q[1] < 0 || q[1] >= h) continue;
          const std::size_t j = static_cast<std::size_t>(q[1]) * w + q[0];
          if (label_[j] != id || sub_[j] >= 0 || xyz_[j].z() > layer_far || !joins(i, j)) continue;
          sub_[j] = 1;
          stack_.push_back(static_cast<int>(j));
        }
      }
      if (static_cast<int>(c.points.size()) < p_.min_cluster_pixels) continue;
      c.box = fit_box(c.points);
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (const auto& p : c.points) m += p.cast<double>();
      c.centroid = m / static_cast<double>(c.points.size());
      c.centroid_odom = odom_T_tof * c.centroid;
      c.range_m = c.centroid.norm();
      c.size_ok = c.box.extents_m[0] >= p_.min_object_size_m && c.box.extents_m[0] <= p_.max_object_size_m;
      clusters_.push_back(std::move(c));
    }
  }
  return clusters_;
}

Reject Segmenter::why_rejected(std::size_t i, const Eigen::Isometry3d& odom_T_tof,
                               const std::optional<Eigen::Vector3d>& head_odom) const {
  const Cluster& c = clusters_[i];
  if (static_cast<int>(c.points.size()) < p_.min_cluster_pixels) return Reject::kFewPixels;
  if (!c.size_ok) return Reject::kSize;
  if (c.range_m > p_.max_distance_m) return Reject::kDistance;
  if (c.centroid_odom.z() < p_.min_height_m || c.centroid_odom.z() > p_.max_height_m) return Reject::kHeight;
  if (head_odom) {
    const Eigen::Vector2d cam = odom_T_tof.translation().head<2>();
    const double r_head = (head_odom->head<2>() - cam).norm();
    const double r_obj = (c.centroid_odom.head<2>() - cam).norm();
    const double lateral = (head_odom->head<2>() - c.centroid_odom.head<2>()).norm();
    if (r_obj > r_head - p_.min_in_front_of_head_m || lateral > p_.max_lateral_from_head_m)
      return Reject::kNotInFront;
  }
  return Reject::kNone;
}

std::optional<std::size_t> Segmenter::select(const Eigen::Isometry3d& odom_T_tof,
                                             const std::optional<Eigen::Vector3d>& head_odom) const {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < clusters_.size(); ++i) {
    if (why_rejected(i, odom_T_tof, head_odom) != Reject::kNone) continue;
    if (!best || clusters_[i].range_m < clusters_[*best].range_m) best = i;
  }
  return best;
}

const Cluster* Segmenter::candidate(const hal::TofFrame& f, const Eigen::Isometry3d& odom_T_tof,
                                    const std::optional<Eigen::Vector3d>& head_odom) {
  segment(f, odom_T_tof);
  const auto i = select(odom_T_tof, head_odom);
  return i ? &clusters_[*i] : nullptr;
}

}  // namespace att::core::showing
