#include "core/pointing/types.hpp"

#include <cmath>
#include <limits>

namespace att::core::pointing {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kRest: return "rest";
    case Phase::kPreparation: return "preparation";
    case Phase::kHold: return "hold";
    case Phase::kRetraction: return "retraction";
  }
  return "?";
}

void ray_point_error(const Ray& ray, const Eigen::Vector3d& p, double& distance_m, double& angle_rad) {
  const Eigen::Vector3d v = p - ray.origin_m;
  const double along = v.dot(ray.direction);
  distance_m = (v - along * ray.direction).norm();
  angle_rad = std::atan2(distance_m, along);
}

TargetMatch match_target(const Ray& ray, const std::vector<Target>& targets, double max_distance_m) {
  TargetMatch best;
  double best_d = std::numeric_limits<double>::infinity();
  const Target* best_t = nullptr;
  double best_angle = 0;
  for (const Target& t : targets) {
    const double along = (t.position_m - ray.origin_m).dot(ray.direction);
    if (along <= 0) continue;  // behind the person
    double d = 0, a = 0;
    ray_point_error(ray, t.position_m, d, a);
    if (d < best_d) {
      best_d = d;
      best_t = &t;
      best_angle = a;
    }
  }
  if (best_t != nullptr && best_d <= max_distance_m) {
    best.name = best_t->name;
    best.distance_m = best_d;
    best.angle_rad = best_angle;
  } else if (best_t != nullptr) {
    best.distance_m = best_d;  // name stays empty: "no target"
    best.angle_rad = best_angle;
  }
  return best;
}

}  // namespace att::core::pointing
