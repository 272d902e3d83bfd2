#include "drivers/sim/rooms.hpp"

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

}  // namespace att::sim
