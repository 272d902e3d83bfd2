#pragma once
// ROS 2 topics as HAL backends (issue 17 item 3, docs/ros2.md "Topics as devices"): the
// `ros2` driver of a device role reads what a robot's ROS 2 drivers publish (urg_node2,
// a base controller, a camera driver) from DDS, with no ROS on the machine.
//
//   devices:
//     laser_low:  {driver: ros2, topic: /laser_low/scan}        # sensor_msgs/LaserScan
//     laser_high: {driver: ros2, topic: /laser_high/scan}
//     odometry:   {driver: ros2, topic: /odom}                  # nav_msgs/Odometry
//     colour:     {driver: ros2, format: image, topic: /camera/color/image_raw}
//                 # or format: compressed (sensor_msgs/CompressedImage, JPEG/PNG)
//     tof:        {driver: ros2, format: points, topic: /camera/depth/points}
//                 # or format: depth (+ intensity_topic) as sensor_msgs/Image pairs
//
// Readers: ROS 2's sensor-data QoS (BEST_EFFORT, KEEP_LAST 5, VOLATILE), which matches
// RELIABLE writers too. Each device has its own reader thread (SCHED_OTHER, never a
// real-time one) that takes the samples' CDR bytes from Cyclone (dds_takecdr), decodes
// them with drivers/ros2msg and converts them with drivers/ros2msg/convert.hpp into a
// small ring the device's read() takes from (swap, no allocation on the reading thread).
// Malformed samples (a decode or conversion error, a stamp far from the wall clock) are
// counted (counters().errors), dropped, and named in health(); samples Cyclone itself
// rejects while deserialising (short, bad encapsulation, lengths past the end) never
// reach us and Cyclone's API gives no count of them.
//
// Stamps: ROS header stamps are wall-clock (system_clock) times; they become hal (steady
// clock) times with the offset between the two clocks at reception (`stamp: header`), or
// the reception time is used (`stamp: receive`, for publishers on sim time).
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "config/src/reader.hpp"
#include "hal/device.hpp"

namespace att::ros2in {

/// The process's DDS domain and Cyclone configuration file (the `ros2:` section's; the
/// participant is shared with the ros2 sink: drivers/dds shared_participant()).
using DdsOptionsFn = std::function<std::pair<int, std::string>()>;

std::unique_ptr<hal::LaserScanner> make_laser(config::Reader& r, const std::string& role, const DdsOptionsFn& dds);
std::unique_ptr<hal::OdometrySource> make_odometry(config::Reader& r, const std::string& role, const DdsOptionsFn& dds);
std::unique_ptr<hal::ColourCamera> make_colour(config::Reader& r, const std::string& role, const DdsOptionsFn& dds);
std::unique_ptr<hal::TofCamera> make_tof(config::Reader& r, const std::string& role, const DdsOptionsFn& dds);

}  // namespace att::ros2in
