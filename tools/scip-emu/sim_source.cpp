#include "tools/scip-emu/sim_source.hpp"

#include <cmath>

#include "drivers/sim/world.hpp"

namespace att::tools {

drivers::hokuyo::ScanSource sim_scan_source(const std::string& scenario_path, int which) {
  auto world = std::make_shared<sim::World>(sim::load_scenario(scenario_path), hal::RobotGeometry{},
                                            sim::SensorProfiles{});
  auto scan = std::make_shared<hal::LaserScan>();
  const double duration = world->scenario().duration_s;
  auto t_first = std::make_shared<double>(NAN);  // the scenario starts with the first scan served
  return [world, scan, which, duration, t_first](std::uint64_t seq, double t_s, std::vector<std::uint32_t>& r,
                                                 std::vector<std::uint32_t>& in) {
    if (std::isnan(*t_first)) *t_first = t_s;
    double t = t_s - *t_first;
    if (duration > 0) t = std::fmod(t, duration);
    world->render_laser(world->stamp_at(t), which, seq, *scan);
    for (std::size_t i = 0; i < r.size(); ++i) {
      const float x = i < scan->ranges_m.size() ? scan->ranges_m[i] : INFINITY;
      r[i] = std::isfinite(x) && x >= scan->range_min_m && x <= scan->range_max_m
                 ? static_cast<std::uint32_t>(std::lround(x * 1000.f))
                 : 1;
      in[i] = i < scan->intensities.size() ? static_cast<std::uint32_t>(std::max(0.f, scan->intensities[i])) : 0;
    }
  };
}

}  // namespace att::tools
