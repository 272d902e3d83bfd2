#include "daemon/sinks/ros2_params.hpp"

#include <cstdlib>
#include <stdexcept>

#include "daemon/paths.hpp"

namespace att::daemon {

void read(config::Reader& r, Ros2Params& p) {
  p.enabled = r.get_bool("enabled", p.enabled, "publish on ROS 2 over DDS (also --ros2)");
  p.domain_id = r.get_int("domain_id", p.domain_id, -1, 232, "", "DDS domain; -1 = ROS_DOMAIN_ID if set, else 0");
  p.ns = r.get_string("namespace", p.ns, "node namespace (absolute); prefixes every topic but /tf and /tf_static");
  if (p.ns.empty() || p.ns[0] != '/') throw config::ConfigError(r.file() + ": ros2.namespace must start with /");
  p.distribution = r.get_string("distribution", p.distribution, "ROS 2 distribution of the peers (Gid layout of "
                                "ros_discovery_info)", {"humble", "iron", "jazzy"});
  p.dds_config = r.get_string("dds_config", p.dds_config, "Cyclone DDS XML file; empty: the shipped loopback-only "
                              "profile in fake mode, Cyclone's default (CYCLONEDDS_URI) otherwise");
  // a tf2 frame id: not empty, no leading '/', no whitespace
  auto frame = [&](const char* key, std::string& v, const char* what) {
    v = r.get_string(key, v, what);
    if (v.empty() || v[0] == '/' || v.find_first_of(" \t\n") != std::string::npos)
      throw config::ConfigError(r.file() + ": ros2." + key + " '" + v + "' is not a tf frame id (not empty, no leading /, no spaces)");
  };
  frame("odom_frame", p.odom_frame, "tf frame of odometry (persons, gestures)");
  frame("base_frame", p.base_frame, "tf frame of the robot base");
  frame("laser_low_frame", p.laser_low_frame, "tf frame of the low laser (/tf_static mount, /scan_low)");
  frame("laser_high_frame", p.laser_high_frame, "tf frame of the high laser (/tf_static mount, /scan_high)");
  frame("torso_frame", p.torso_frame, "tf frame after the torso yaw joint (head chain on /tf)");
  frame("neck_pan_frame", p.neck_pan_frame, "tf frame after the neck pan joint");
  frame("neck_tilt_frame", p.neck_tilt_frame, "tf frame after the neck tilt joint (the cameras' parent)");
  frame("colour_frame", p.colour_frame, "tf optical frame of the colour camera");
  frame("tof_frame", p.tof_frame, "tf optical frame of the ToF camera (/tof/points)");
  frame("body_frame_prefix", p.body_frame_prefix, "prefix of the tf frame of each track (body_<id>, REP 155)");
  p.scans = r.get_bool("scans", p.scans, "also publish the two laser scans (sensor_msgs/LaserScan)");
  p.joint_states = r.get_bool("joint_states", p.joint_states, "also publish the head's joint states");
  p.tof_cloud = r.get_bool("tof_cloud", p.tof_cloud, "also publish the ToF cloud (sensor_msgs/PointCloud2, organised, "
                           "x y z intensity in the ToF optical frame)");
  p.diagnostics_period_s = r.get_double("diagnostics_period_s", p.diagnostics_period_s, 0.1, 60.0, "s",
                                        "period of /diagnostics");
}

int effective_domain(const Ros2Params& p) {
  if (p.domain_id >= 0) return p.domain_id;
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (!env || !*env) return 0;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) throw std::runtime_error(std::string("ROS_DOMAIN_ID '") + env + "' is not 0..232");
  return static_cast<int>(v);
}

std::pair<int, std::string> dds_domain_and_config(const Ros2Params& p, bool fake) {
  std::string file = p.dds_config;
  if (file.empty() && fake) {
    file = find_data("dds/cyclonedds-loopback.xml");
    if (file.empty()) throw std::runtime_error("ros2: the loopback DDS profile dds/cyclonedds-loopback.xml is not installed");
  }
  return {effective_domain(p), file};
}

}  // namespace att::daemon
