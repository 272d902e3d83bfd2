#include "drivers/sim/rooms.hpp"

#include <algorithm>
#include <cmath>

namespace att::sim {

Scenario plain_room(const std::string& name, std::uint64_t seed, double x_min_m, double x_max_m, double half_width_m) {
  Scenario sc;
  sc.name = name;
  sc.seed = seed;
  Material wall;
  wall.colour = {170, 180, 190};
  wall.reflectivity = 0.6f;
  const Eigen::Vector2d a(x_min_m, -half_width_m), b(x_max_m, -half_width_m), c(x_max_m, half_width_m),
      d(x_min_m, half_width_m);
  add_wall(sc.room, a, b, 2.5, 0.1, wall);
  add_wall(sc.room, b, c, 2.5, 0.1, wall);
  add_wall(sc.room, c, d, 2.5, 0.1, wall);
  add_wall(sc.room, d, a, 2.5, 0.1, wall);
  return sc;
}

double add_show_script(PersonSpec& p, const std::vector<std::string>& objects, double first_stand_s, double show_s,
                       double between_s) {
  Action stand;
  stand.kind = Action::Kind::kStand;
  stand.duration_s = first_stand_s;
  p.script.push_back(stand);
  double total = first_stand_s;
  for (const auto& o : objects) {
    Action show;
    show.kind = Action::Kind::kShow;
    show.object = o;
    show.duration_s = show_s;
    p.script.push_back(show);
    stand.duration_s = between_s;
    p.script.push_back(stand);
    total += show_s + between_s;
  }
  return total;
}

std::array<double, hal::kJointCount> aim_tof_at(const hal::RobotGeometry& g, const Eigen::Vector3d& target_base) {
  std::array<double, hal::kJointCount> q{0, 0, 0};
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector3d p = g.base_to_tof_optical(q).inverse() * target_base;  // x right, y down, z fwd
    const double ex = std::atan2(p.x(), p.z()), ey = std::atan2(p.y(), p.z());
    if (std::abs(ex) < 1e-4 && std::abs(ey) < 1e-4) break;
    q[1] -= ex;  // pan: positive turns left (about z up)
    q[2] += ey;  // tilt: positive looks down (about y)
    for (std::size_t j = 1; j < 3; ++j) q[j] = std::clamp(q[j], g.limits[j].min_rad, g.limits[j].max_rad);
  }
  return q;
}

Eigen::Vector3d show_region(const PersonSpec& p) {
  return Eigen::Vector3d(p.start_m.x() - 0.3, p.start_m.y(), 0.72 * p.height_m);
}

}  // namespace att::sim
