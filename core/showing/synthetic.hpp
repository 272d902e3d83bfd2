#pragma once
// Test support (tests and benchmarks only): a synthetic ToF frame of axis-aligned boxes
// in the camera optical frame, and a camera pose looking horizontally from a given height.
// Header-only so that tests/benchmarks need no extra library.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "hal/geometry.hpp"
#include "hal/types.hpp"

namespace att::core::showing::synthetic {

struct AaBox {  ///< optical frame: x right, y down, z forward
  Eigen::Vector3d lo, hi;
};

/// odom_T_optical for a camera at (0, 0, height) looking along odom +x.
inline Eigen::Isometry3d camera_pose(double height_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);  // optical x (right) = odom -y
  R.col(1) = Eigen::Vector3d(0, 0, -1);  // optical y (down)  = odom -z
  R.col(2) = Eigen::Vector3d(1, 0, 0);   // optical z (fwd)   = odom +x
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0, 0, height_m);
  return T;
}

/// SR4000-like intrinsics, 176 x 144, 43.6 x 34.6 deg.
inline hal::Intrinsics tof_intrinsics() { return hal::intrinsics_from_fov(176, 144, 43.6, 34.6); }

/// Ray-casts the boxes (nearest hit); floor_y_m > 0 adds the floor plane y = floor_y_m
/// (optical frame of a horizontal camera). Depth noise: sd_m * z^2 (seeded).
inline void render(const std::vector<AaBox>& boxes, double floor_y_m, double noise_sd_m, std::uint64_t seed,
                   hal::TofFrame& f) {
  f.intrinsics = tof_intrinsics();
  const auto& k = f.intrinsics;
  f.depth_m.assign(static_cast<std::size_t>(k.width * k.height), 0.f);
  f.amplitude.assign(f.depth_m.size(), 0.5f);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double best = 1e9;
      for (const auto& b : boxes) {
        double t0 = 0, t1 = 1e9;
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
          if (std::abs(d[a]) < 1e-12) {
            if (0 < b.lo[a] || 0 > b.hi[a]) hit = false;
            continue;
          }
          double ta = b.lo[a] / d[a], tb = b.hi[a] / d[a];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta), t1 = std::min(t1, tb);
          if (t0 > t1) hit = false;
        }
        if (hit && t0 > 0 && t0 < best) best = t0;
      }
      if (floor_y_m > 0 && d.y() > 1e-9) best = std::min(best, floor_y_m / d.y());
      if (best < 1e8) {
        const double z = best * d.z();
        f.depth_m[static_cast<std::size_t>(v * k.width + u)] = static_cast<float>(z + noise_sd_m * z * z * N(rng));
      }
    }
}

/// A person (torso, legs, head) standing at distance `person_z_m` in front of a wall at
/// `wall_z_m`, holding an object box of the given size (x width, y height, z depth)
/// centred at `object_centre` (optical frame), with the forearm reaching from the torso
/// to the object's right edge. Camera 1.4 m above the floor.
inline std::vector<AaBox> person_with_object(double person_z_m, double wall_z_m, const Eigen::Vector3d& object_centre,
                                             const Eigen::Vector3d& object_size, bool with_object = true) {
  std::vector<AaBox> s;
  const double cam_h = 1.4;
  auto y_of = [&](double height) { return cam_h - height; };  // odom z -> optical y
  s.push_back({{-3, y_of(2.5), wall_z_m}, {3, y_of(0), wall_z_m + 0.1}});                            // wall
  s.push_back({{-0.2, y_of(1.5), person_z_m}, {0.2, y_of(0.85), person_z_m + 0.25}});               // torso
  s.push_back({{-0.15, y_of(0.85), person_z_m + 0.05}, {0.15, y_of(0.0), person_z_m + 0.2}});        // legs
  s.push_back({{-0.09, y_of(1.75), person_z_m + 0.02}, {0.09, y_of(1.52), person_z_m + 0.2}});       // head
  s.push_back({{-0.05, y_of(1.52), person_z_m + 0.05}, {0.05, y_of(1.5), person_z_m + 0.15}});       // neck
  if (with_object) {
    const Eigen::Vector3d lo = object_centre - object_size / 2, hi = object_centre + object_size / 2;
    s.push_back({lo, hi});
    // forearm: from the object's back to the torso front, a little right of the object
    s.push_back({{hi.x() - 0.04, object_centre.y() + 0.02, hi.z() - 0.02},
                 {hi.x() + 0.03, object_centre.y() + 0.09, person_z_m + 0.01}});
  }
  return s;
}

}  // namespace att::core::showing::synthetic
