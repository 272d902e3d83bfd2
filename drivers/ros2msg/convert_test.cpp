#include "drivers/ros2msg/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace att;
using namespace att::ros2msg;

namespace {
hal::Time at(double s) { return hal::time_from_seconds(s); }

// Encode then decode: what a recording or a DDS peer would hand back.
template <class M> M wire(const M& m) {
  std::vector<uint8_t> b;
  encode(m, b);
  M back;
  decode(b.data(), b.size(), back);
  return back;
}

hal::TofFrame tof_frame() {
  hal::TofFrame f;
  f.header.stamp = at(12.5);
  f.header.frame_id = "tof_optical";
  f.intrinsics = {16, 12, 20.0, 21.0, 7.5, 5.5, 0, 0};
  f.amplitude_max = 1000.f;
  for (int v = 0; v < 12; ++v)
    for (int u = 0; u < 16; ++u) {
      f.depth_m.push_back((u + v) % 7 == 0 ? 0.f : 1.0f + 0.01f * static_cast<float>(u * v));
      f.amplitude.push_back(static_cast<float>(10 * u + v));
    }
  return f;
}
}  // namespace

TEST(Convert, TimeKeepsNanoseconds) {
  const hal::Time t(std::chrono::nanoseconds(1234567890123LL));
  Time r = to_ros_time(t);
  EXPECT_EQ(r.sec, 1234);
  EXPECT_EQ(r.nanosec, 567890123u);
  EXPECT_EQ(to_hal_time(r), t);
  EXPECT_EQ(to_ros_time(hal::Time(std::chrono::nanoseconds(-5))).sec, 0);
}

TEST(Convert, LaserScanRoundTrip) {
  hal::LaserScan s;
  s.header.stamp = at(3.25);
  s.header.frame_id = "laser_low";
  s.angle_min_rad = -2.0f;
  s.angle_increment_rad = 0.01f;
  s.range_min_m = 0.02f;
  s.range_max_m = 30.f;
  s.time_increment_s = 1e-4f;
  for (int i = 0; i < 401; ++i) s.ranges_m.push_back(1.f + 0.001f * static_cast<float>(i));
  s.ranges_m[7] = std::numeric_limits<float>::infinity();
  s.intensities.assign(401, 5.f);
  LaserScan m;
  to_ros(s, m, "front_laser");
  EXPECT_EQ(m.header.frame_id, "front_laser");
  EXPECT_FLOAT_EQ(m.angle_max, -2.0f + 400 * 0.01f);
  EXPECT_FLOAT_EQ(m.scan_time, 401 * 1e-4f);
  hal::LaserScan b;
  to_hal(wire(m), b);
  EXPECT_EQ(b.header.stamp, s.header.stamp);
  EXPECT_EQ(b.header.frame_id.view(), "front_laser");
  EXPECT_EQ(b.angle_min_rad, s.angle_min_rad);
  EXPECT_EQ(b.angle_increment_rad, s.angle_increment_rad);
  EXPECT_EQ(b.range_max_m, s.range_max_m);
  EXPECT_EQ(b.time_increment_s, s.time_increment_s);
  EXPECT_EQ(b.ranges_m, s.ranges_m);
  EXPECT_EQ(b.intensities, s.intensities);
  to_ros(s, m);  // frame kept when none given
  EXPECT_EQ(m.header.frame_id, "laser_low");
  m.intensities.resize(3);
  EXPECT_THROW(to_hal(m, b), ConvertError);
}

TEST(Convert, OdometryRoundTripAndYaw) {
  hal::Odometry o;
  o.header.stamp = at(1.0);
  o.x_m = 1.5, o.y_m = -2.0, o.yaw_rad = 2.9;
  o.vx_m_s = 0.4, o.vy_m_s = 0.1, o.wz_rad_s = -0.3;
  Odometry m;
  to_ros(o, m, {"odom", "base_footprint"});
  EXPECT_EQ(m.header.frame_id, "odom");
  EXPECT_EQ(m.child_frame_id, "base_footprint");
  EXPECT_NEAR(m.pose.pose.orientation.z, std::sin(1.45), 1e-12);
  hal::Odometry b;
  to_hal(wire(m), b);
  EXPECT_EQ(b.header.stamp, o.header.stamp);
  EXPECT_NEAR(b.x_m, 1.5, 1e-12);
  EXPECT_NEAR(b.y_m, -2.0, 1e-12);
  EXPECT_NEAR(b.yaw_rad, 2.9, 1e-12);
  EXPECT_EQ(b.vx_m_s, 0.4);
  EXPECT_EQ(b.vy_m_s, 0.1);
  EXPECT_EQ(b.wz_rad_s, -0.3);
  m.pose.pose.orientation = {0, 0, 0, 0};
  EXPECT_THROW(to_hal(m, b), ConvertError);
}

TEST(Convert, TofCloudRoundTripFitsTheIntrinsics) {
  const hal::TofFrame f = tof_frame();
  PointCloud2 c;
  to_ros(f, c);
  EXPECT_EQ(c.height, 12u);
  EXPECT_EQ(c.width, 16u);
  EXPECT_EQ(c.point_step, 16u);
  ASSERT_EQ(c.fields.size(), 4u);
  EXPECT_EQ(c.fields[3].name, "intensity");
  EXPECT_FALSE(c.is_dense);
  hal::TofFrame b;
  to_hal(wire(c), b, {nullptr, 1000.f});
  EXPECT_EQ(b.header.stamp, f.header.stamp);
  EXPECT_EQ(b.header.frame_id.view(), "tof_optical");
  EXPECT_EQ(b.intrinsics.width, 16);
  EXPECT_EQ(b.intrinsics.height, 12);
  EXPECT_NEAR(b.intrinsics.fx, 20.0, 1e-3);
  EXPECT_NEAR(b.intrinsics.fy, 21.0, 1e-3);
  EXPECT_NEAR(b.intrinsics.cx, 7.5, 1e-3);
  EXPECT_NEAR(b.intrinsics.cy, 5.5, 1e-3);
  EXPECT_EQ(b.depth_m, f.depth_m);  // z is stored as it was
  EXPECT_EQ(b.amplitude, f.amplitude);
  EXPECT_EQ(b.amplitude_max, 1000.f);
  // Given intrinsics win over the fit.
  hal::Intrinsics k = f.intrinsics;
  k.k1 = 0.1;
  to_hal(c, b, {&k, 1.f});
  EXPECT_EQ(b.intrinsics.k1, 0.1);
  // An unorganised cloud, or one without z, is refused with the reason.
  PointCloud2 flat = c;
  flat.height = 1;
  flat.width = 192;
  flat.row_step = 192 * 16;
  EXPECT_THROW(to_hal(flat, b), ConvertError);
  PointCloud2 noz = c;
  noz.fields.erase(noz.fields.begin() + 2);
  try {
    to_hal(noz, b);
    FAIL();
  } catch (const ConvertError& e) {
    EXPECT_NE(std::string(e.what()).find("x, y and z"), std::string::npos);
  }
  PointCloud2 shortc = c;
  shortc.data.resize(100);
  EXPECT_THROW(to_hal(shortc, b), ConvertError);
}

TEST(Convert, TofDepthImagesRoundTrip) {
  const hal::TofFrame f = tof_frame();
  Image d, i;
  to_ros_depth(f, d, i);
  EXPECT_EQ(d.encoding, "32FC1");
  hal::TofFrame b;
  to_hal(wire(d), &i, f.intrinsics, b, 1000.f);
  EXPECT_EQ(b.depth_m, f.depth_m);
  EXPECT_EQ(b.amplitude, f.amplitude);
  EXPECT_EQ(b.intrinsics.fx, 20.0);
  // 16UC1 millimetres, as a depth camera driver publishes it.
  Image mm;
  mm.width = 2, mm.height = 1, mm.encoding = "16UC1", mm.step = 4;
  mm.data = {0xe8, 0x03, 0, 0};  // 1000 mm, 0 (invalid)
  to_hal(mm, nullptr, {}, b);
  ASSERT_EQ(b.depth_m.size(), 2u);
  EXPECT_FLOAT_EQ(b.depth_m[0], 1.0f);
  EXPECT_EQ(b.depth_m[1], 0.f);
  mm.encoding = "rgb8";
  EXPECT_THROW(to_hal(mm, nullptr, {}, b), ConvertError);
  i.width = 3;
  EXPECT_THROW(to_hal(d, &i, {}, b), ConvertError);
}

TEST(Convert, ColourImageRawAndJpeg) {
  hal::ColourImage c;
  c.header.stamp = at(2.0);
  c.header.frame_id = "camera_optical";
  c.intrinsics = {32, 24, 30, 30, 16, 12, 0, 0};
  for (int v = 0; v < 24; ++v)
    for (int u = 0; u < 32; ++u) c.bgr.insert(c.bgr.end(), {uint8_t(8 * u), uint8_t(10 * v), 128});
  Image m;
  to_ros(c, m);
  EXPECT_EQ(m.encoding, "bgr8");
  hal::ColourImage b;
  to_hal(wire(m), b, c.intrinsics);
  EXPECT_EQ(b.bgr, c.bgr);
  EXPECT_EQ(b.intrinsics.fx, 30.0);
  EXPECT_EQ(b.header.stamp, c.header.stamp);
  // rgb8 is swapped to BGR.
  Image rgb = m;
  rgb.encoding = "rgb8";
  to_hal(rgb, b);
  EXPECT_EQ(b.bgr[0], c.bgr[2]);
  EXPECT_EQ(b.bgr[2], c.bgr[0]);
  EXPECT_EQ(b.intrinsics.width, 32);
  // JPEG: lossy, but close on a smooth image.
  CompressedImage j;
  to_ros(c, j, 95);
  EXPECT_EQ(j.format, "jpeg");
  ASSERT_GT(j.data.size(), 100u);
  EXPECT_EQ(j.data[0], 0xff);
  EXPECT_EQ(j.data[1], 0xd8);
  to_hal(wire(j), b);
  ASSERT_EQ(b.bgr.size(), c.bgr.size());
  double err = 0;
  for (std::size_t k = 0; k < c.bgr.size(); ++k) err += std::abs(int(b.bgr[k]) - int(c.bgr[k]));
  EXPECT_LT(err / static_cast<double>(c.bgr.size()), 4.0);
  j.data.assign(50, 7);
  EXPECT_THROW(to_hal(j, b), ConvertError);
  m.data.resize(10);
  EXPECT_THROW(to_hal(m, b), ConvertError);
  m.encoding = "yuv422";
  EXPECT_THROW(to_hal(m, b), ConvertError);
}

TEST(Convert, JointStatesRoundTripByName) {
  hal::JointStates j;
  j.header.stamp = at(4.0);
  j.position_rad = {0.1, -0.2, 0.3};
  j.velocity_rad_s = {1.0, 2.0, 3.0};
  j.valid = {true, false, true};
  JointState m;
  to_ros(j, m);
  ASSERT_EQ(m.name.size(), 2u);
  EXPECT_EQ(m.name[1], "neck_tilt");
  hal::JointStates b;
  to_hal(wire(m), b);
  EXPECT_EQ(b.valid, j.valid);
  EXPECT_EQ(b.position_rad[2], 0.3);
  EXPECT_EQ(b.velocity_rad_s[0], 1.0);
  EXPECT_EQ(b.position_rad[1], 0.0);
  // Other names, another order, extra joints ignored.
  JointState o;
  o.name = {"wheel", "neck", "torso"};
  o.position = {9, 0.5, 0.25};
  to_hal(o, b, {"torso", "neck", "tilt"});
  EXPECT_EQ(b.valid, (std::array<bool, 3>{true, true, false}));
  EXPECT_EQ(b.position_rad[1], 0.5);
  EXPECT_EQ(b.velocity_rad_s[0], 0.0);
  o.position.pop_back();
  EXPECT_THROW(to_hal(o, b), ConvertError);
}
