#pragma once
// The whole configuration of one daemon run: every section of attentiond.yaml read
// through config::Reader (types, ranges, unknown keys -> ConfigError file:line:key).
// Driver sections (`devices:`) are read by the driver factories when the daemon builds
// its devices; read_settings only keeps their node.
#include <Eigen/Core>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config/bind/daemon.hpp"
#include "config/src/reader.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/torso_detector.hpp"
#include "core/tracking/person_tracker.hpp"
#include "hal/geometry.hpp"

namespace att::daemon {

struct Target {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< odometry frame
};

struct Settings {
  std::string file;
  YAML::Node doc;  ///< the parsed file (the live `set` op edits a clone)
  config::DaemonParams daemon;
  hal::RobotGeometry geometry;
  YAML::Node devices;       ///< `devices:` map, read by the registry
  std::string scenario;     ///< `sim.scenario` as written (resolved by the daemon)
  bool targets_from_scenario = true;  ///< sim: use the scenario's targets if `targets` is empty
  std::vector<Target> targets;
  std::string leg_model;    ///< `models.legs` as written
  core::people::LegDetectorParams legs;
  core::people::TorsoDetectorParams torsos;
  core::tracking::TrackerParams tracker;
};

/// Reads every section of doc. Throws config::ConfigError.
Settings read_settings(const YAML::Node& doc, const std::string& file, config::SchemaLog* log = nullptr);
/// load_yaml_file + read_settings.
Settings load_settings(const std::string& file, config::SchemaLog* log = nullptr);

/// Dotted keys that `set` may change while running (and SIGHUP applies).
bool is_live_key(const std::string& key);
const std::vector<std::string>& live_prefixes();

}  // namespace att::daemon
