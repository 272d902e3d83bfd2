#pragma once
// The one driver registry: device class + driver name -> factory. Filled by one
// explicit call, register_builtin_drivers(), from the daemon's start-up (no static
// initialisers). The config selects a driver per device role:
//
//   devices:
//     laser_low:  {driver: sim}            # or hokuyo, replay, fake
//     joints:     {driver: canopen, ...}
//
// A factory gets the shared DriverContext (geometry, the simulated world if any, the
// head joints at a time t for cameras that need them) and the Reader of its device map
// (the `driver` key already consumed); it declares and reads its own parameters. An
// unknown driver name is a ConfigError naming file:line:key.
//
// Built-in drivers always available:
//   fake  minimal generators of well-formed samples (and on-purpose faults, key
//         `fault: none|off|stuck|intermittent`), for tests of the daemon itself.
//   sim   the simulated world (drivers/sim) when it is built into this binary: lasers,
//         cameras and odometry from drivers/sim/devices.hpp; the joints are the CANopen
//         master driving three simulated CiA 402 drives on an in-process CAN bus
//         (drivers/canopen, "canopen-sim"), or the fake joints if canopen is absent.
//   canopen  real CiA 402 drives over SocketCAN (params: see config/bind/canopen.hpp).
//   none  (handled by the daemon) the device is absent.
//   ros2  ROS 2 topics over DDS (drivers/ros2in) for lasers, odometry, colour and ToF.
// Others (hokuyo, canopen, replay, v4l2, ...) are registered when their libraries are.
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "config/src/reader.hpp"
#include "hal/device.hpp"
#include "hal/geometry.hpp"

namespace att::sim {
class World;
}

namespace att::drivers {

/// Roles of the devices in the daemon (also the keys under `devices:`).
inline constexpr std::array<const char*, 6> kDeviceRoles{"laser_low", "laser_high", "tof", "colour", "odometry",
                                                         "joints"};

struct DriverContext {
  hal::RobotGeometry geometry;
  /// Scenario file for sim drivers (config `sim.scenario` or --scenario).
  std::string scenario_path;
  /// Further folders the simulator searches for object textures (<name>.png).
  std::vector<std::string> object_texture_dirs;
  /// Head joint positions at t (from the joint-state history); for simulated cameras.
  std::function<std::array<double, hal::kJointCount>(hal::Time)> head_joints;
  /// `sim.sensors` map (sensor profiles of the simulated devices) and its file.
  YAML::Node sim_sensors;
  std::string config_file;
  /// The simulated world, created by the first sim factory that needs it (shared by
  /// every sim driver so they see the same people). The daemon re-anchors its time
  /// origin (set_t0) right before the devices start.
  std::shared_ptr<sim::World> world;
  /// Scenario duration (s) once a world exists; 0 = unknown / endless.
  double scenario_duration_s = 0.0;
  /// Time origin of the world (steady clock) once it exists.
  hal::Time world_t0{};
  /// The process's DDS domain and Cyclone configuration file (the `ros2:` section), for
  /// the ros2 drivers (drivers/ros2in); called only by them.
  std::function<std::pair<int, std::string>()> dds;
};

template <class Dev>
using Factory = std::function<std::unique_ptr<Dev>(DriverContext&, const std::string& role, config::Reader&)>;

class Registry {
 public:
  template <class Dev>
  void add(const std::string& name, Factory<Dev> f) {
    map<Dev>()[name] = std::move(f);
  }
  template <class Dev>
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& [n, f] : map<Dev>()) out.push_back(n);
    return out;
  }
  /// Reads `driver` from r and builds that driver. Throws config::ConfigError for an
  /// unknown name, std::runtime_error from the factory for devices that cannot be set up.
  template <class Dev>
  std::unique_ptr<Dev> make(DriverContext& ctx, const std::string& role, config::Reader& r,
                            const std::string& default_driver) const {
    std::string known;
    for (const auto& n : names<Dev>()) known += (known.empty() ? "" : "|") + n;
    const std::string name = r.get_string("driver", default_driver, "driver for " + role + " (" + known + ")");
    auto it = map<Dev>().find(name);
    if (it == map<Dev>().end()) r.fail("driver", "unknown driver '" + name + "' (known: " + known + ")");
    return it->second(ctx, role, r);
  }

 private:
  template <class Dev>
  std::map<std::string, Factory<Dev>>& map() {
    return std::get<std::map<std::string, Factory<Dev>>>(maps_);
  }
  template <class Dev>
  const std::map<std::string, Factory<Dev>>& map() const {
    return std::get<std::map<std::string, Factory<Dev>>>(maps_);
  }
  std::tuple<std::map<std::string, Factory<hal::LaserScanner>>, std::map<std::string, Factory<hal::TofCamera>>,
             std::map<std::string, Factory<hal::ColourCamera>>, std::map<std::string, Factory<hal::OdometrySource>>,
             std::map<std::string, Factory<hal::JointBus>>>
      maps_;
};

/// Registers every driver built into this binary. Call once at start-up.
void register_builtin_drivers(Registry& r);

/// Compiled-in driver families, for --version and status ("fake", "sim", "hokuyo", ...).
std::vector<std::string> builtin_driver_families();

}  // namespace att::drivers
