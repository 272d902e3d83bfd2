#include "daemon/settings.hpp"

#include <algorithm>

namespace att::daemon {

namespace {

void read_targets(config::Reader& root, Settings& s) {
  YAML::Node t = root.raw("targets", "list", "pointing targets: list of {name, position_m: [x, y, z]} (odom frame, m)");
  if (!t || t.IsNull()) return;
  if (!t.IsSequence()) root.fail("targets", "expected a list of {name, position_m}");
  for (std::size_t i = 0; i < t.size(); ++i) {
    config::Reader r(t[i], root.file(), "targets[" + std::to_string(i) + "]");
    Target x;
    x.name = r.get_string("name", "", "target name");
    if (x.name.empty()) r.fail("name", "a target needs a name");
    const auto p = r.get_doubles("position_m", {0, 0, 0}, 3, "m", "target position in the odometry frame");
    x.position_m = {p[0], p[1], p[2]};
    r.finish();
    s.targets.push_back(x);
  }
}

}  // namespace

Settings read_settings(const YAML::Node& doc, const std::string& file, config::SchemaLog* log) {
  Settings s;
  s.file = file;
  s.doc = doc;
  config::Reader root(doc, file, "", log);
  {
    auto r = root.child("daemon", "daemon: real-time, socket, queues, threads");
    config::read(r, s.daemon);
  }
  {
    auto r = root.child("geometry", "robot geometry (hal::RobotGeometry)");
    config::read(r, s.geometry);
  }
  s.devices = root.raw("devices", "map", "one map per device role {driver: NAME, ...driver parameters}");
  if (s.devices && !s.devices.IsNull() && !s.devices.IsMap()) root.fail("devices", "expected a map of device roles");
  {
    auto r = root.child("sim", "simulated hardware (driver: sim)");
    s.scenario = r.get_string("scenario", "config/scenarios/demo.yaml",
                              "scenario file (relative: searched in the data directories); --scenario overrides");
    s.targets_from_scenario = r.get_bool("targets_from_scenario", true,
                                         "use the scenario's pointing targets when `targets` is empty");
    s.sim_sensors = r.raw("sensors", "map", "sensor profiles of the simulated devices (drivers/sim/devices.hpp)");
    r.finish();
  }
  {
    auto r = root.child("people", "laser leg and torso detectors (paper III-A)");
    config::read(r, s.people);
    r.finish();
  }
  {
    auto r = root.child("tracking", "multi-hypothesis person tracker (paper III-A)");
    config::read(r, s.tracker);
    r.finish();
  }
  {
    auto r = root.child("ros2", "ROS 2 over DDS (docs/ros2.md); off unless enabled here or by --ros2");
    read(r, s.ros2);
    r.finish();
  }
  {
    auto r = root.child("gaze", "gaze scheduler (paper III-C)");
    config::read(r, s.gaze);
    r.finish();
  }
  {
    auto r = root.child("verify", "face and upper-body verification of tracks (paper III-B)");
    config::read(r, s.verify);
    // the daemon's own key in this section: how often the vision thread runs the verifier
    s.verify_rate_hz = r.get_double("rate_hz", 0.0, 0.0, 100.0, "Hz",
                                    "verifier runs per second on the colour stream (0 = every frame); live");
    r.finish();
  }
  {
    auto r = root.child("pointing", "pointing gestures from the ToF camera (paper V)");
    config::read(r, s.pointing);
    r.finish();
  }
  {
    auto r = root.child("showing", "showing gestures (paper IV)");
    config::read(r, s.showing);
    r.finish();
  }
  {
    auto r = root.child("models", "model files (relative: searched in the data directories)");
    s.pointing_model = r.get_string("pointing_hmm", "config/models/pointing_hmm.yaml",
                                     "gesture-phase HMM (attention-train pointing); missing or \"\" = built-in");
    r.finish();
  }
  {
    auto r = root.child("foxglove", "Foxglove WebSocket live view (docs/liveview.md)");
    read(r, s.foxglove);
    r.finish();
  }
  for (auto [key, what] : {std::pair{"record", "MCAP recording (docs/recording.md); off unless enabled"},
                           std::pair{"replay", "--replay FILE.mcap: topics per device, speed"}}) {
    auto r = root.child(key, what);
    if (key == std::string("record")) read(r, s.record);
    else read(r, s.replay);
    r.finish();
  }
  read_targets(root, s);
  root.finish();
  return s;
}

Settings load_settings(const std::string& file, config::SchemaLog* log) {
  return read_settings(config::load_yaml_file(file), file, log);
}

const std::vector<std::string>& live_prefixes() {
  // Everything here is picked up by its owning thread between frames (a LatestBox or an
  // atomic; the showing stage is rebuilt off the real-time path and swapped in).
  static const std::vector<std::string> p{
      "daemon.look_at_duration_s", "daemon.log_level", "daemon.fault_log_interval_ms", "daemon.stale_after_ms",
      "daemon.stale_after_periods",
      "daemon.print_events",
      "gaze.weights", "gaze.target_verifications", "gaze.discount_views", "gaze.comm_center_x_m",
      "gaze.comm_center_y_m", "gaze.comm_radius_m", "gaze.comm_falloff_m", "gaze.max_range_m", "gaze.dwell_s",
      "gaze.default_head_height_m", "gaze.torso_share", "gaze.fov_margin_rad", "gaze.velocity_scale",
      "pointing.target.max_distance_m",
      "showing.track", "showing.recognise", "showing.segment",
      "verify.rate_hz"};
  return p;
}

namespace {
void flatten_into(const YAML::Node& n, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      flatten_into(kv.second, prefix.empty() ? k : prefix + "." + k, out);
    }
  } else if (n.IsScalar()) {
    out[prefix] = n.Scalar();
  } else if (n.IsSequence()) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    out[prefix] = e.c_str();
  } else {
    out[prefix] = "";
  }
}
}  // namespace

std::map<std::string, std::string> flatten(const YAML::Node& doc) {
  std::map<std::string, std::string> out;
  if (doc && doc.IsMap()) flatten_into(doc, "", out);
  return out;
}

std::vector<std::string> changed_keys(const YAML::Node& before, const YAML::Node& after) {
  const auto a = flatten(before), b = flatten(after);
  std::vector<std::string> out;
  for (const auto& [k, v] : a) {
    auto it = b.find(k);
    if (it == b.end() || it->second != v) out.push_back(k);
  }
  for (const auto& [k, v] : b) {
    if (!a.count(k)) out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool is_live_key(const std::string& key) {
  for (const auto& p : live_prefixes()) {
    if (key == p || key.rfind(p + ".", 0) == 0) return true;
  }
  return false;
}

}  // namespace att::daemon
