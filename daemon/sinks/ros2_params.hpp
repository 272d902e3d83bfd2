#pragma once
// The `ros2:` section (docs/ros2.md, docs/config.md): attentiond as a ROS 2 node over DDS.
//
//   ros2:
//     enabled: false          # or --ros2
//     domain_id: -1           # -1: ROS_DOMAIN_ID if set, else 0
//     namespace: /            # node /<namespace>/attentiond; prefixes our topics
//     distribution: humble    # humble | iron | jazzy (ros_discovery_info's Gid layout)
//     dds_config: ""          # Cyclone XML; "" = fake mode: config/dds/cyclonedds-loopback.xml,
//                             #   hardware: Cyclone's default (CYCLONEDDS_URI)
//     odom_frame: odom
//     base_frame: base_link
//     laser_low_frame: laser_low      # the other tf frames of the scene (docs/ros2.md)
//     laser_high_frame: laser_high
//     torso_frame: torso_yaw_link
//     neck_pan_frame: neck_pan_link
//     neck_tilt_frame: neck_tilt_link
//     colour_frame: colour_optical
//     tof_frame: tof_optical
//     body_frame_prefix: body_        # body_<id> per track (REP 155)
//     scans: false            # publish the two laser scans
//     joint_states: false     # publish the head's joint states
//     tof_cloud: false        # publish the ToF cloud (sensor_msgs/PointCloud2)
//     diagnostics_period_s: 1.0
#include <string>
#include <utility>

#include "config/src/reader.hpp"

namespace att::daemon {

struct Ros2Params {
  bool enabled = false;
  int domain_id = -1;
  std::string ns = "/";
  std::string distribution = "humble";
  std::string dds_config;
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string laser_low_frame = "laser_low";
  std::string laser_high_frame = "laser_high";
  std::string torso_frame = "torso_yaw_link";
  std::string neck_pan_frame = "neck_pan_link";
  std::string neck_tilt_frame = "neck_tilt_link";
  std::string colour_frame = "colour_optical";
  std::string tof_frame = "tof_optical";
  std::string body_frame_prefix = "body_";
  bool scans = false;
  bool joint_states = false;
  bool tof_cloud = false;
  double diagnostics_period_s = 1.0;
};

void read(config::Reader& r, Ros2Params& p);
/// domain_id, or ROS_DOMAIN_ID (0..232) when it is -1, else 0. Throws on a bad variable.
int effective_domain(const Ros2Params& p);
/// The DDS domain and Cyclone configuration file of the process (the sink and the ros2
/// drivers share one participant): effective_domain(), and dds_config, or in fake mode
/// the shipped loopback-only profile when that is empty ("" = Cyclone's default). Throws
/// std::runtime_error on a bad ROS_DOMAIN_ID or a loopback profile that is not installed.
std::pair<int, std::string> dds_domain_and_config(const Ros2Params& p, bool fake);

}  // namespace att::daemon
