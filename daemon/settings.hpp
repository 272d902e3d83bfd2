#pragma once
// The whole configuration of one daemon run: every section of attentiond.yaml read
// through config::Reader (types, ranges, unknown keys -> ConfigError file:line:key).
// Driver sections (`devices:`) are read by the driver factories when the daemon builds
// its devices; read_settings only keeps their node.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config/bind/daemon.hpp"
#include "config/src/reader.hpp"
#include "config/bind/gaze.hpp"
#include "config/bind/people.hpp"
#include "config/bind/pointing.hpp"
#include "config/bind/showing.hpp"
#include "config/bind/verify.hpp"
#include "config/bind/tracking.hpp"
#include "core/gaze/gaze_scheduler.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/torso_detector.hpp"
#include "core/tracking/person_tracker.hpp"
#include "daemon/sinks/foxglove_config.hpp"
#include "daemon/sinks/record_params.hpp"
#include "daemon/sinks/ros2_params.hpp"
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
  YAML::Node sim_sensors;   ///< `sim.sensors` (read by the sim drivers' world)
  bool targets_from_scenario = true;  ///< sim: use the scenario's targets if `targets` is empty
  std::vector<Target> targets;
  config::PeopleDetectionParams people;  ///< `people:` (leg model path, legs, torso)
  core::tracking::TrackerParams tracker;  ///< `tracking:`
  core::gaze::GazeParams gaze;            ///< `gaze:`
  core::verify::VerifierParams verify;    ///< `verify:`
  double verify_rate_hz = 0;              ///< `verify.rate_hz`: verifier runs per second (0 = every colour frame)
  core::pointing::PointingParams pointing;  ///< `pointing:`
  std::string pointing_model;             ///< `models.pointing_hmm` ("" = built-in)
  config::ShowingConfig showing;          ///< `showing:` (+ object database)
  FoxgloveParams foxglove;                ///< `foxglove:` (daemon/sinks/foxglove_config.hpp)
  RecordParams record;                    ///< `record:` (daemon/sinks/record.hpp)
  ReplayParams replay;                    ///< `replay:` (--replay FILE.mcap)
  Ros2Params ros2;                        ///< `ros2:` (daemon/sinks/ros2_params.hpp)
};

/// Reads every section of doc. Throws config::ConfigError.
Settings read_settings(const YAML::Node& doc, const std::string& file, config::SchemaLog* log = nullptr);
/// load_yaml_file + read_settings.
Settings load_settings(const std::string& file, config::SchemaLog* log = nullptr);

/// Dotted keys that `set` may change while running (and SIGHUP applies): a key is live
/// if it equals one of live_prefixes() or lies below one (`gaze.weights.angle`).
bool is_live_key(const std::string& key);
const std::vector<std::string>& live_prefixes();

/// Every scalar leaf of a YAML document as dotted key -> text (sequences and maps that
/// are not sections, e.g. `targets`, as their YAML dump under their own key).
std::map<std::string, std::string> flatten(const YAML::Node& doc);
/// Keys whose value differs between two documents (added, removed or changed).
std::vector<std::string> changed_keys(const YAML::Node& before, const YAML::Node& after);

}  // namespace att::daemon
