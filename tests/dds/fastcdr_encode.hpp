#pragma once
// Encoders of the sensor messages the Fast DDS peer publishes (sensor_msgs/LaserScan,
// nav_msgs/Odometry), written against the .msg files with eProsima Fast CDR, not with
// attentiond's drivers/ros2msg: what a ROS 2 driver on rmw_fastrtps would put on the wire.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include "tests/dds/fastcdr_decode.hpp"

namespace att::testing {

class Enc {
 public:
  Enc() : cdr_(buf_, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR) {
    cdr_.serialize_encapsulation();
  }
  template <class T> Enc& operator<<(const T& v) { cdr_ << v; return *this; }
  Enc& header(const RosTime& t, const std::string& frame) { cdr_ << t.sec << t.nanosec << frame; return *this; }
  std::vector<uint8_t> bytes() {
    const auto* p = reinterpret_cast<const uint8_t*>(buf_.getBuffer());
    return {p, p + cdr_.getSerializedDataLength()};
  }

 private:
  eprosima::fastcdr::FastBuffer buf_;
  eprosima::fastcdr::Cdr cdr_;
};

struct ScanValues {
  float angle_min = 0, angle_max = 0, angle_increment = 0, time_increment = 0, scan_time = 0;
  float range_min = 0, range_max = 0;
  std::vector<float> ranges, intensities;
};

inline std::vector<uint8_t> encode_scan(const RosTime& t, const std::string& frame, const ScanValues& s) {
  Enc e;
  e.header(t, frame) << s.angle_min << s.angle_max << s.angle_increment << s.time_increment << s.scan_time
                     << s.range_min << s.range_max << s.ranges << s.intensities;
  return e.bytes();
}

/// Planar odometry: position (x, y), yaw, planar twist; z, roll, pitch and covariances 0.
inline std::vector<uint8_t> encode_odometry(const RosTime& t, const std::string& frame, const std::string& child,
                                            double x, double y, double yaw, double vx, double vy, double wz) {
  Enc e;
  e.header(t, frame) << child;
  e << x << y << 0.0 << 0.0 << 0.0 << std::sin(yaw / 2) << std::cos(yaw / 2);  // pose.position, orientation
  for (int i = 0; i < 36; ++i) e << 0.0;                                         // pose.covariance
  e << vx << vy << 0.0 << 0.0 << 0.0 << wz;                                      // twist.linear, angular
  for (int i = 0; i < 36; ++i) e << 0.0;                                         // twist.covariance
  return e.bytes();
}

}  // namespace att::testing
