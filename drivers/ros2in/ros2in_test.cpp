// The ros2 HAL backends against a second DDS participant in this process (Cyclone on the
// loopback-only profile, in a network namespace with only lo: ctest runs this through
// tests/dds/netns.sh): samples through with the stamps and values converted, a RELIABLE
// writer matched too, malformed samples counted and dropped, health while waiting,
// depth + intensity pairing, bad configuration.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "drivers/dds/dds.hpp"
#include "drivers/ros2in/ros2in.hpp"
#include "drivers/ros2msg/convert.hpp"
#include "hal/geometry.hpp"
#include "ros2_types.h"
#include "tests/dds/only_loopback.hpp"

namespace {

using namespace att;
using namespace std::chrono_literals;

constexpr int kDomain = 19;

ros2in::DdsOptionsFn dds_options() {
  return [] { return std::pair<int, std::string>(kDomain, att::testing::loopback_config()); };
}

template <class F>
bool wait_for(F f, int ms = 5000) {
  for (int i = 0; i < ms / 10; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return f();
}

std::chrono::nanoseconds wall_minus_steady() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()) -
         std::chrono::duration_cast<std::chrono::nanoseconds>(hal::Clock::now().time_since_epoch());
}

/// A ROS stamp (wall clock) of steady time t, and the header of it.
builtin_interfaces_msg_dds__Time_ ros_stamp(hal::Time t) {
  const std::int64_t n = (t.time_since_epoch() + wall_minus_steady()).count();
  return {static_cast<int32_t>(n / 1000000000), static_cast<uint32_t>(n % 1000000000)};
}

char* cstr(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class Seq, class T>
Seq seq(std::vector<T>& v) {
  return Seq{static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()), v.empty() ? nullptr : v.data(), false};
}

class Ros2In : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string others = att::testing::non_loopback_interfaces();
    ASSERT_TRUE(others.empty()) << "network interfaces besides lo: " << others
                                << "-- run through tests/dds/netns.sh (nothing may leave the machine)";
    dds::ParticipantOptions o;
    o.domain = kDomain;
    o.config_file = att::testing::loopback_config();
    peer_ = std::make_unique<dds::Participant>(o);  // a participant of its own: samples go over lo
  }
  config::Reader reader(const std::string& yaml) {
    node_ = YAML::Load(yaml);
    return config::Reader(node_, "test.yaml", "devices.x");
  }
  std::unique_ptr<dds::Participant> peer_;
  YAML::Node node_;
};

sensor_msgs_msg_dds__LaserScan_ scan_msg(hal::Time t, std::vector<float>& ranges, const std::string& frame) {
  sensor_msgs_msg_dds__LaserScan_ m{};
  m.header = {ros_stamp(t), cstr(frame)};
  m.angle_min = -1.0f;
  m.angle_increment = 0.01f;
  m.angle_max = m.angle_min + m.angle_increment * static_cast<float>(ranges.size() - 1);
  m.range_min = 0.02f;
  m.range_max = 30.f;
  m.ranges = seq<dds_sequence_float>(ranges);
  return m;
}

TEST_F(Ros2In, LaserScansThroughMalformedOnesCountedAndDropped) {
  auto r = reader("{topic: /laser_low/scan}");
  auto laser = ros2in::make_laser(r, "laser_low", dds_options());
  EXPECT_EQ(laser->driver_name(), "ros2");
  laser->start();
  const dds_entity_t w = peer_->writer("rt/laser_low/scan", &sensor_msgs_msg_dds__LaserScan__desc,
                                       "sensor_msgs/msg/LaserScan", dds::Qos::kSensor);
  ASSERT_TRUE(wait_for([&] { return dds::matched_readers(w) == 1; }));
  // waiting: degraded, and says on what
  const hal::Health waiting = laser->health();
  EXPECT_EQ(waiting.state, hal::HealthState::kDegraded);
  EXPECT_NE(waiting.reason.find("no sample yet on /laser_low/scan (1 writers matched)"), std::string::npos)
      << waiting.reason;

  std::vector<float> ranges = {1.f, 2.f, 3.f, 4.f};
  const std::string frame = "laser";
  std::vector<hal::Time> sent;
  hal::LaserScan got;
  for (int i = 0; i < 5; ++i) {
    const hal::Time t = hal::Clock::now() - 10ms;
    sent.push_back(t);
    ranges[0] = static_cast<float>(i);
    const auto m = scan_msg(t, ranges, frame);
    ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
    ASSERT_EQ(laser->read(got, 2s), hal::ReadStatus::kOk) << i;
    EXPECT_EQ(got.ranges_m.size(), 4u);
    EXPECT_EQ(got.ranges_m[0], static_cast<float>(i));
    EXPECT_FLOAT_EQ(got.angle_min_rad, -1.0f);
    EXPECT_FLOAT_EQ(got.angle_increment_rad, 0.01f);
    EXPECT_EQ(got.header.frame_id.str(), "laser");
    // the wall-clock stamp back on the steady clock (the two clocks' offset drifts by
    // far less than this between the writer and the reader)
    EXPECT_LT(std::abs(hal::to_seconds(got.header.stamp - t)), 0.002) << i;
  }
  EXPECT_EQ(laser->health().state, hal::HealthState::kOk) << laser->health().reason;
  EXPECT_EQ(laser->counters().samples, 5u);
  EXPECT_EQ(laser->counters().errors, 0u);

  // malformed: no ranges; a stamp 100 s old (another clock); then a good one
  std::vector<float> none;
  auto empty = scan_msg(hal::Clock::now(), ranges, frame);
  empty.ranges = seq<dds_sequence_float>(none);
  ASSERT_EQ(dds_write(w, &empty), DDS_RETCODE_OK);
  const auto old = scan_msg(hal::Clock::now() - 100s, ranges, frame);
  ASSERT_EQ(dds_write(w, &old), DDS_RETCODE_OK);
  ASSERT_TRUE(wait_for([&] { return laser->counters().errors == 2; })) << laser->counters().errors;
  EXPECT_EQ(laser->read(got, 100ms), hal::ReadStatus::kTimeout) << "the malformed samples are dropped";
  const hal::Health bad = laser->health();
  EXPECT_EQ(bad.state, hal::HealthState::kDegraded);
  EXPECT_NE(bad.reason.find("malformed"), std::string::npos) << bad.reason;
  EXPECT_NE(bad.reason.find("from the wall clock"), std::string::npos) << bad.reason;
  ranges[0] = 9.f;
  const auto good = scan_msg(hal::Clock::now(), ranges, frame);
  ASSERT_EQ(dds_write(w, &good), DDS_RETCODE_OK);
  ASSERT_EQ(laser->read(got, 2s), hal::ReadStatus::kOk);
  EXPECT_EQ(got.ranges_m[0], 9.f);
  EXPECT_EQ(laser->health().state, hal::HealthState::kOk);
  EXPECT_EQ(laser->counters().samples, 6u);
  laser->stop();
}

TEST_F(Ros2In, OdometryFromAReliableWriterWithReceiveStamps) {
  auto r = reader("{topic: /odom, stamp: receive}");
  auto odom = ros2in::make_odometry(r, "odometry", dds_options());
  odom->start();
  // a RELIABLE writer (what most base controllers use) matches the BEST_EFFORT reader
  const dds_entity_t w =
      peer_->writer("rt/odom", &nav_msgs_msg_dds__Odometry__desc, "nav_msgs/msg/Odometry", dds::Qos::kDefault);
  ASSERT_TRUE(wait_for([&] { return dds::matched_readers(w) == 1; }));
  nav_msgs_msg_dds__Odometry_ m{};
  const std::string odom_frame = "odom", base = "base_link";
  m.header = {{1, 0}, cstr(odom_frame)};  // 1970: only fine because stamp: receive
  m.child_frame_id = cstr(base);
  m.pose.pose.position = {1.5, -2.0, 0.0};
  m.pose.pose.orientation = {0.0, 0.0, std::sin(0.3), std::cos(0.3)};  // yaw 0.6
  m.twist.twist.linear = {0.2, 0.0, 0.0};
  m.twist.twist.angular = {0.0, 0.0, 0.1};
  const hal::Time before = hal::Clock::now();
  ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  hal::Odometry got;
  ASSERT_EQ(odom->read(got, 2s), hal::ReadStatus::kOk);
  EXPECT_NEAR(got.x_m, 1.5, 1e-9);
  EXPECT_NEAR(got.y_m, -2.0, 1e-9);
  EXPECT_NEAR(got.yaw_rad, 0.6, 1e-9);
  EXPECT_NEAR(got.vx_m_s, 0.2, 1e-9);
  EXPECT_NEAR(got.wz_rad_s, 0.1, 1e-9);
  EXPECT_GE(got.header.stamp, before);
  EXPECT_LE(got.header.stamp, hal::Clock::now());
  // NaN pose: malformed
  m.pose.pose.position.x = std::nan("");
  ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  ASSERT_TRUE(wait_for([&] { return odom->counters().errors == 1; }));
  EXPECT_EQ(odom->read(got, 50ms), hal::ReadStatus::kTimeout);
  odom->stop();
}

TEST_F(Ros2In, ColourFromCompressedJpegAndRawImages) {
  hal::ColourImage src;
  src.intrinsics = hal::intrinsics_from_fov(32, 24, 60.0);
  src.bgr.resize(32 * 24 * 3);
  for (std::size_t i = 0; i < src.bgr.size(); ++i) src.bgr[i] = static_cast<std::uint8_t>(i % 3 == 2 ? 200 : 40);
  ros2msg::CompressedImage jpeg;
  ros2msg::to_ros(src, jpeg, 95, "colour_optical");

  auto rc = reader("{format: compressed, topic: /cam/compressed, hfov_deg: 60}");
  auto cam = ros2in::make_colour(rc, "colour", dds_options());
  cam->start();
  const dds_entity_t w = peer_->writer("rt/cam/compressed", &sensor_msgs_msg_dds__CompressedImage__desc,
                                       "sensor_msgs/msg/CompressedImage", dds::Qos::kSensor);
  ASSERT_TRUE(wait_for([&] { return dds::matched_readers(w) == 1; }));
  sensor_msgs_msg_dds__CompressedImage_ m{};
  m.header = {ros_stamp(hal::Clock::now()), cstr(jpeg.header.frame_id)};
  m.format = cstr(jpeg.format);
  m.data = seq<dds_sequence_uint8>(jpeg.data);
  ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  hal::ColourImage got;
  ASSERT_EQ(cam->read(got, 2s), hal::ReadStatus::kOk);
  EXPECT_EQ(got.intrinsics.width, 32);
  EXPECT_EQ(got.intrinsics.height, 24);
  EXPECT_NEAR(got.intrinsics.fx, src.intrinsics.fx, 1e-6) << "intrinsics from hfov_deg";
  ASSERT_EQ(got.bgr.size(), src.bgr.size());
  EXPECT_NEAR(got.bgr[2], 200, 8);  // JPEG is lossy
  EXPECT_NEAR(got.bgr[0], 40, 8);
  // not an image: counted, dropped
  std::vector<std::uint8_t> junk = {1, 2, 3};
  m.data = seq<dds_sequence_uint8>(junk);
  ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  ASSERT_TRUE(wait_for([&] { return cam->counters().errors == 1; }));
  cam->stop();

  auto ri = reader("{format: image, topic: /cam/raw}");
  auto raw = ros2in::make_colour(ri, "colour", dds_options());
  raw->start();
  const dds_entity_t wi =
      peer_->writer("rt/cam/raw", &sensor_msgs_msg_dds__Image__desc, "sensor_msgs/msg/Image", dds::Qos::kSensor);
  ASSERT_TRUE(wait_for([&] { return dds::matched_readers(wi) == 1; }));
  ros2msg::Image img;
  ros2msg::to_ros(src, img, "colour_optical");
  sensor_msgs_msg_dds__Image_ mi{};
  mi.header = {ros_stamp(hal::Clock::now()), cstr(img.header.frame_id)};
  mi.height = img.height;
  mi.width = img.width;
  mi.encoding = cstr(img.encoding);
  mi.step = img.step;
  mi.data = seq<dds_sequence_uint8>(img.data);
  ASSERT_EQ(dds_write(wi, &mi), DDS_RETCODE_OK);
  ASSERT_EQ(raw->read(got, 2s), hal::ReadStatus::kOk);
  EXPECT_EQ(got.bgr, src.bgr);
  // data shorter than step * height: counted, dropped
  std::vector<std::uint8_t> half(img.data.begin(), img.data.begin() + static_cast<long>(img.data.size() / 2));
  mi.data = seq<dds_sequence_uint8>(half);
  ASSERT_EQ(dds_write(wi, &mi), DDS_RETCODE_OK);
  ASSERT_TRUE(wait_for([&] { return raw->counters().errors == 1; }));
  EXPECT_EQ(raw->read(got, 50ms), hal::ReadStatus::kTimeout);
  raw->stop();
}

hal::TofFrame tof_frame() {
  hal::TofFrame f;
  f.intrinsics = hal::intrinsics_from_fov(16, 12, 50.0);
  f.depth_m.resize(16 * 12);
  f.amplitude.resize(16 * 12);
  for (std::size_t i = 0; i < f.depth_m.size(); ++i) {
    f.depth_m[i] = 1.0f + 0.01f * static_cast<float>(i % 16);
    f.amplitude[i] = 0.5f;
  }
  f.amplitude_max = 1.f;
  return f;
}

sensor_msgs_msg_dds__Image_ c_image(ros2msg::Image& m, builtin_interfaces_msg_dds__Time_ stamp) {
  sensor_msgs_msg_dds__Image_ o{};
  o.header = {stamp, cstr(m.header.frame_id)};
  o.height = m.height;
  o.width = m.width;
  o.encoding = cstr(m.encoding);
  o.step = m.step;
  o.data = seq<dds_sequence_uint8>(m.data);
  return o;
}

TEST_F(Ros2In, TofFromDepthAndIntensityImagesPairedByStamp) {
  const hal::TofFrame src = tof_frame();
  ros2msg::Image depth, intensity;
  ros2msg::to_ros_depth(src, depth, intensity, "tof_optical");
  auto r = reader("{format: depth, topic: /tof/depth, intensity_topic: /tof/intensity, hfov_deg: 50}");
  auto tof = ros2in::make_tof(r, "tof", dds_options());
  tof->start();
  const dds_entity_t wd =
      peer_->writer("rt/tof/depth", &sensor_msgs_msg_dds__Image__desc, "sensor_msgs/msg/Image", dds::Qos::kSensor);
  const dds_entity_t wa =
      peer_->writer("rt/tof/intensity", &sensor_msgs_msg_dds__Image__desc, "sensor_msgs/msg/Image", dds::Qos::kSensor);
  ASSERT_TRUE(wait_for([&] { return dds::matched_readers(wd) == 1 && dds::matched_readers(wa) == 1; }));
  const auto t1 = ros_stamp(hal::Clock::now() - 5ms);
  const auto t2 = ros_stamp(hal::Clock::now());
  // an intensity image of another frame first: the depth image waits for its own
  auto a1 = c_image(intensity, t1);
  auto d2 = c_image(depth, t2);
  auto a2 = c_image(intensity, t2);
  ASSERT_EQ(dds_write(wa, &a1), DDS_RETCODE_OK);
  ASSERT_EQ(dds_write(wd, &d2), DDS_RETCODE_OK);
  hal::TofFrame got;
  EXPECT_EQ(tof->read(got, 200ms), hal::ReadStatus::kTimeout) << "no pair yet";
  ASSERT_EQ(dds_write(wa, &a2), DDS_RETCODE_OK);
  ASSERT_EQ(tof->read(got, 2s), hal::ReadStatus::kOk);
  ASSERT_EQ(got.depth_m.size(), src.depth_m.size());
  EXPECT_NEAR(got.depth_m[5], src.depth_m[5], 1e-6);
  EXPECT_NEAR(got.amplitude[5], 0.5f, 1e-6);
  EXPECT_NEAR(got.intrinsics.fx, src.intrinsics.fx, 1e-6);
  EXPECT_EQ(tof->counters().samples, 1u);
  tof->stop();
}

TEST_F(Ros2In, TofFromAnOrganisedPointCloud) {
  const hal::TofFrame src = tof_frame();
  ros2msg::PointCloud2 cloud;
  ros2msg::to_ros(src, cloud, "tof_optical");
  auto r = reader("{topic: /tof/points}");
  auto tof = ros2in::make_tof(r, "tof", dds_options());
  tof->start();
  const dds_entity_t w = peer_->writer("rt/tof/points", &sensor_msgs_msg_dds__PointCloud2__desc,
                                       "sensor_msgs/msg/PointCloud2", dds::Qos::kSensor);
  ASSERT_TRUE(wait_for([&] { return dds::matched_readers(w) == 1; }));
  std::vector<sensor_msgs_msg_dds__PointField_> fields;
  for (auto& f : cloud.fields) fields.push_back({cstr(f.name), f.offset, f.datatype, f.count});
  sensor_msgs_msg_dds__PointCloud2_ m{};
  m.header = {ros_stamp(hal::Clock::now()), cstr(cloud.header.frame_id)};
  m.height = cloud.height;
  m.width = cloud.width;
  m.fields = seq<dds_sequence_sensor_msgs_msg_dds__PointField_>(fields);
  m.is_bigendian = cloud.is_bigendian;
  m.point_step = cloud.point_step;
  m.row_step = cloud.row_step;
  m.data = seq<dds_sequence_uint8>(cloud.data);
  m.is_dense = cloud.is_dense;
  ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  hal::TofFrame got;
  ASSERT_EQ(tof->read(got, 2s), hal::ReadStatus::kOk);
  EXPECT_EQ(got.intrinsics.width, 16);
  EXPECT_NEAR(got.intrinsics.fx, src.intrinsics.fx, 1e-3) << "fitted to the cloud";
  EXPECT_NEAR(got.depth_m[7], src.depth_m[7], 1e-5);
  // no x/y/z fields: counted, dropped
  fields.resize(1);
  fields[0] = {cstr(cloud.fields[3].name), 0, 7, 1};
  m.fields = seq<dds_sequence_sensor_msgs_msg_dds__PointField_>(fields);
  ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  ASSERT_TRUE(wait_for([&] { return tof->counters().errors == 1; }));
  tof->stop();
}

TEST_F(Ros2In, BadConfigurationIsAClearError) {
  auto r1 = reader("{topic: scan}");
  EXPECT_THROW(ros2in::make_laser(r1, "laser_low", dds_options()), config::ConfigError);
  auto r2 = reader("{format: depth}");
  EXPECT_THROW(ros2in::make_tof(r2, "tof", dds_options()), config::ConfigError);
  auto r3 = reader("{topic: /odom, stamp: sometimes}");
  EXPECT_THROW(ros2in::make_odometry(r3, "odometry", dds_options()), config::ConfigError);
  auto r4 = reader("{topic: /odom, qos: reliable}");
  EXPECT_THROW(ros2in::make_odometry(r4, "odometry", dds_options()), config::ConfigError) << "unknown key";
  // another DDS configuration than the process's participant has: a clear error
  auto r5 = reader("{}");
  const auto other = [] { return std::pair<int, std::string>(kDomain + 1, att::testing::loopback_config()); };
  auto first = ros2in::make_laser(r5, "laser_low", dds_options());
  auto r6 = reader("{}");
  EXPECT_THROW(ros2in::make_laser(r6, "laser_high", other), std::runtime_error);
}

}  // namespace
