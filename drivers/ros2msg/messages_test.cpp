#include "drivers/ros2msg/messages.hpp"

#include <gtest/gtest.h>

using namespace att::ros2msg;

namespace {
std::vector<uint8_t> bytes(std::initializer_list<int> v) {
  std::vector<uint8_t> out;
  for (int b : v) out.push_back(static_cast<uint8_t>(b));
  return out;
}
std::string error_of(const std::vector<uint8_t>& b, auto msg) {
  try {
    decode(b.data(), b.size(), msg);
  } catch (const att::cdr::Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Ros2Msg, HeaderBytesByHand) {
  Header h;
  h.stamp = {1, 2};
  h.frame_id = "ab";
  std::vector<uint8_t> out;
  encode(h, out);
  // encapsulation, sec, nanosec, string length 3 (with NUL), "ab\0"
  EXPECT_EQ(out, bytes({0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 'a', 'b', 0}));
  Header back;
  decode(out.data(), out.size(), back);
  EXPECT_EQ(back.frame_id, "ab");
  EXPECT_EQ(back.stamp.nanosec, 2u);
}

TEST(Ros2Msg, Float64AlignsToEightAfterTheEncapsulation) {
  PointStamped p;
  p.header.frame_id = "m";  // 4+4 stamp, 4 len, "m\0" -> 14 bytes, pad to 16
  p.point = {1.0, 2.0, 3.0};
  std::vector<uint8_t> out;
  encode(p, out);
  ASSERT_EQ(out.size(), 4u + 16 + 24);
  EXPECT_EQ(out[4 + 14], 0);
  EXPECT_EQ(out[4 + 15], 0);
  double x;
  std::memcpy(&x, out.data() + 4 + 16, 8);
  EXPECT_EQ(x, 1.0);
}

TEST(Ros2Msg, EmptySequenceHasNoPadding) {
  JointState j;  // header (stamp 8, frame "" = len 1 + NUL -> 13), 4 counts of 0
  std::vector<uint8_t> out;
  encode(j, out);
  // 8 stamp + 4 + 1 -> 13, pad to 16, 4 counts -> 32
  EXPECT_EQ(out.size(), 4u + 32);
}

TEST(Ros2Msg, RoundTripsAMarkerArray) {
  MarkerArray a;
  Marker m;
  m.header.frame_id = "odom";
  m.ns = "persons";
  m.id = 7;
  m.type = Marker::CYLINDER;
  m.pose.position = {1, 2, 0.5};
  m.scale = {0.4, 0.4, 1.8};
  m.color = {1, 0.5f, 0, 1};
  m.points = {{1, 2, 3}, {4, 5, 6}};
  m.colors = {{1, 0, 0, 1}};
  m.text = "7";
  m.texture.data = {1, 2, 3};
  m.uv_coordinates = {{0.5f, 0.25f}};
  m.mesh_file.filename = "x.stl";
  m.mesh_use_embedded_materials = true;
  a.markers = {m, m};
  a.markers[1].action = Marker::DELETE;
  std::vector<uint8_t> out;
  encode(a, out);
  MarkerArray b;
  decode(out.data(), out.size(), b);
  ASSERT_EQ(b.markers.size(), 2u);
  EXPECT_EQ(b.markers[0].ns, "persons");
  EXPECT_EQ(b.markers[0].points[1].y, 5.0);
  EXPECT_EQ(b.markers[0].uv_coordinates[0].v, 0.25f);
  EXPECT_EQ(b.markers[1].action, Marker::DELETE);
  EXPECT_TRUE(b.markers[1].mesh_use_embedded_materials);
  std::vector<uint8_t> again;
  encode(b, again);
  EXPECT_EQ(again, out);
}

TEST(Ros2Msg, RejectsBadEncapsulation) {
  EXPECT_NE(error_of(bytes({0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0}), Time{}).find("big-endian"), std::string::npos);
  EXPECT_NE(error_of(bytes({0, 7, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0}), Time{}).find("XCDR2"), std::string::npos);
  EXPECT_NE(error_of(bytes({0, 1}), Time{}).find("encapsulation"), std::string::npos);
}

TEST(Ros2Msg, RejectsShortInputAndNamesTheField) {
  std::string e = error_of(bytes({0, 1, 0, 0, 1, 0, 0, 0, 2, 0}), Time{});
  EXPECT_NE(e.find("short input"), std::string::npos) << e;
  EXPECT_NE(e.find("nanosec"), std::string::npos) << e;
  EXPECT_NE(e.find("builtin_interfaces/msg/Time"), std::string::npos) << e;
}

TEST(Ros2Msg, HugeSequenceCountIsRejectedBeforeAllocating) {
  LaserScan s;
  std::vector<uint8_t> out;
  encode(s, out);
  // the ranges count sits right after 7 floats following the 13-byte header (+3 pad)
  size_t at = 4 + 16 + 28;
  out[at] = out[at + 1] = out[at + 2] = out[at + 3] = 0xff;
  std::string e = error_of(out, LaserScan{});
  EXPECT_NE(e.find("4294967295 elements"), std::string::npos) << e;
  EXPECT_NE(e.find("ranges"), std::string::npos) << e;
  // a sequence of structs is checked against the smallest wire size of one element
  MarkerArray a;
  encode(a, out);
  out[4] = 0x00; out[5] = 0x10; out[6] = 0; out[7] = 0;  // 4096 markers, no bytes
  e = error_of(out, MarkerArray{});
  EXPECT_NE(e.find("4096 elements"), std::string::npos) << e;
}

TEST(Ros2Msg, RejectsStringPastTheEndAndUnterminated) {
  std::vector<uint8_t> b = bytes({0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 100, 0, 0, 0, 'a'});
  EXPECT_NE(error_of(b, Header{}).find("string length 100"), std::string::npos);
  b = bytes({0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 'a', 'b'});
  EXPECT_NE(error_of(b, Header{}).find("NUL"), std::string::npos);
}

TEST(Ros2Msg, RejectsTrailingBytes) {
  Time t;
  std::vector<uint8_t> out;
  encode(t, out);
  out.resize(out.size() + 3, 0);  // RTPS padding is fine
  Time back;
  EXPECT_NO_THROW(decode(out.data(), out.size(), back));
  out.resize(out.size() + 1, 0);
  EXPECT_NE(error_of(out, Time{}).find("unread bytes"), std::string::npos);
}

TEST(Ros2Msg, DecodeFailureLeavesTheTargetUntouched) {
  JointState j;
  j.name = {"keep"};
  std::vector<uint8_t> b = bytes({0, 1, 0, 0});
  EXPECT_THROW(decode(b.data(), b.size(), j), att::cdr::Error);
  EXPECT_EQ(j.name.size(), 1u);
}

TEST(Ros2Msg, SchemaTextsHaveTheirDependencies) {
  std::string_view s = schema_text<Odometry>();
  ASSERT_FALSE(s.empty());
  // the type's own fields come before the first dependency
  EXPECT_LT(s.find("\nstd_msgs/Header header"), s.find("\n=========="));
  EXPECT_LT(s.find("\ngeometry_msgs/TwistWithCovariance twist"), s.find("\n=========="));
  for (const char* dep : {"MSG: std_msgs/Header", "MSG: geometry_msgs/PoseWithCovariance", "MSG: geometry_msgs/Twist",
                          "MSG: geometry_msgs/Quaternion", "MSG: builtin_interfaces/Time"})
    EXPECT_NE(s.find(dep), std::string_view::npos) << dep;
  EXPECT_NE(schema_text<Marker>().find("MSG: visualization_msgs/MeshFile"), std::string_view::npos);
  EXPECT_EQ(known_types().size(), 30u);
  EXPECT_NE(schema_text<DiagnosticArray>().find("MSG: diagnostic_msgs/KeyValue"), std::string_view::npos);
  EXPECT_TRUE(schema_text("foo_msgs/msg/Bar").empty());
}
