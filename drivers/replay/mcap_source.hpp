#pragma once
// hal samples from an MCAP file (drivers/mcap): our own recordings (daemon/sinks/record.hpp)
// and rosbag2 MCAP files from a ROS 2 robot. One topic per device role, in the order of
// drivers/registry.hpp kDeviceRoles (laser_low, laser_high, tof, colour, odometry, joints);
// "" = that role is not replayed. Accepted message types (CDR, drivers/ros2msg/convert.hpp):
//   laser_low, laser_high  sensor_msgs/msg/LaserScan
//   tof                    sensor_msgs/msg/PointCloud2 (organised, x y z [intensity]);
//                          intrinsics from the channel's "attentiond.intrinsics" metadata
//                          (our recordings), else McapOptions::tof_intrinsics if set, else
//                          fitted to the cloud
//   colour                 sensor_msgs/msg/Image (bgr8, rgb8, bgra8, rgba8, mono8) or
//                          sensor_msgs/msg/CompressedImage (JPEG, PNG)
//   odometry               nav_msgs/msg/Odometry
//   joints                 sensor_msgs/msg/JointState (torso_yaw, neck_pan, neck_tilt)
// A topic of another type is an error at open (naming the file, topic and type); a message
// that does not decode is skipped and counted (errors()). Stamps: the message's header
// stamp, or its log time when the header stamp is zero, as nanoseconds on the hal clock
// (to_hal_time). Messages come in file order (log-time order for our recordings).
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "drivers/mcap/mcap.hpp"
#include "hal/types.hpp"

namespace att::drivers::replay {

inline constexpr std::size_t kMcapRoles = 6;

class SampleVisitor {
 public:
  virtual ~SampleVisitor() = default;
  virtual void on_laser(int /*which: 0 low, 1 high*/, const hal::LaserScan& /*scan*/) {}
  virtual void on_tof(const hal::TofFrame& /*frame*/) {}
  virtual void on_colour(const hal::ColourImage& /*image*/) {}
  virtual void on_odometry(const hal::Odometry& /*odom*/) {}
  virtual void on_joints(const hal::JointStates& /*joints*/) {}
};

struct McapOptions {
  std::array<std::string, kMcapRoles> topics{"/scan_low", "/scan_high", "/tof/points", "/camera/image_raw", "/odom",
                                             "/joint_states"};
  hal::Intrinsics tof_intrinsics;     ///< width 0 = not given
  hal::Intrinsics colour_intrinsics;  ///< fx, fy, cx, cy of colour images (width 0 = not given)
  float tof_amplitude_max = 1.f;
};

class McapSource {
 public:
  /// Opens the file and checks the types of the mapped topics it lists (in its summary).
  /// Throws std::runtime_error naming the file (mcap::Error for a file that is not MCAP).
  McapSource(const std::string& path, McapOptions options);
  ~McapSource();

  /// Role i's topic is in the file's summary (a file without a summary: true for every mapped role).
  bool has(std::size_t role) const;
  /// Calls the visitor for every message of a mapped topic, in file order; `keep_going`
  /// (optional) is asked before each and stops the scan when false. A file cut short
  /// ends the scan (complete == false, reason); corrupt content throws mcap::Error.
  mcap::ScanResult run(SampleVisitor& v, const std::function<bool()>& keep_going = {});
  /// Messages of mapped topics that did not decode (skipped).
  std::uint64_t errors() const { return errors_; }
  const std::string& last_error() const { return last_error_; }
  /// A key of the "attentiond.config" metadata record of our recordings ("" if absent;
  /// read from the start of the file).
  std::string recorded(const std::string& key);
  const std::string& path() const { return path_; }

 private:
  struct Decoders;
  std::string path_;
  McapOptions opt_;
  std::unique_ptr<mcap::Reader> reader_;
  std::unique_ptr<Decoders> dec_;
  std::map<std::string, std::string> recorded_;
  bool recorded_read_ = false;
  std::uint64_t errors_ = 0;
  std::string last_error_;
};

}  // namespace att::drivers::replay
