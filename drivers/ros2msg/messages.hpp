#pragma once
// ROS 2 (Humble) message types attentiond publishes and records, as plain structs, with
// CDR encode/decode (wire format in cdr.hpp) and the ros2msg schema text of each type.
//
//   std::vector<uint8_t> bytes;
//   att::ros2msg::encode(scan, bytes);                 // 00 01 00 00 + CDR
//   att::ros2msg::decode(bytes.data(), bytes.size(), scan2);   // throws att::cdr::Error
//   att::ros2msg::type_name<LaserScan>()  -> "sensor_msgs/msg/LaserScan"
//   att::ros2msg::schema_text<LaserScan>() -> the .msg text with its dependencies
//
// Field names, order and types follow the Humble .msg files exactly (schemas.inc is
// generated from them: tests/npm/gen_schemas.js); tests/npm checks the bytes against
// @foxglove/rosmsg2-serialization. Fields are visited with visit_fields(v, msg), which
// calls v(name, field) for each field in wire order (used by the codec and the tests).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "drivers/ros2msg/cdr.hpp"

namespace att::ros2msg {

struct Time { int32_t sec = 0; uint32_t nanosec = 0; };
struct Duration { int32_t sec = 0; uint32_t nanosec = 0; };
struct Header { Time stamp; std::string frame_id; };
struct ColorRGBA { float r = 0, g = 0, b = 0, a = 0; };

struct Point { double x = 0, y = 0, z = 0; };
struct Vector3 { double x = 0, y = 0, z = 0; };
struct Quaternion { double x = 0, y = 0, z = 0, w = 1; };
struct Pose { Point position; Quaternion orientation; };
struct Transform { Vector3 translation; Quaternion rotation; };
struct TransformStamped { Header header; std::string child_frame_id; Transform transform; };
struct PointStamped { Header header; Point point; };
struct Twist { Vector3 linear; Vector3 angular; };
struct PoseWithCovariance { Pose pose; std::array<double, 36> covariance{}; };
struct TwistWithCovariance { Twist twist; std::array<double, 36> covariance{}; };

struct LaserScan {
  Header header;
  float angle_min = 0, angle_max = 0, angle_increment = 0, time_increment = 0, scan_time = 0;
  float range_min = 0, range_max = 0;
  std::vector<float> ranges, intensities;
};
struct PointField {
  enum : uint8_t { INT8 = 1, UINT8 = 2, INT16 = 3, UINT16 = 4, INT32 = 5, UINT32 = 6, FLOAT32 = 7, FLOAT64 = 8 };
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 0;
};
struct PointCloud2 {
  Header header;
  uint32_t height = 0, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0, row_step = 0;
  std::vector<uint8_t> data;
  bool is_dense = false;
};
struct CompressedImage { Header header; std::string format; std::vector<uint8_t> data; };
struct Image {
  Header header;
  uint32_t height = 0, width = 0;
  std::string encoding;
  uint8_t is_bigendian = 0;
  uint32_t step = 0;
  std::vector<uint8_t> data;
};
struct JointState {
  Header header;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};
struct Odometry { Header header; std::string child_frame_id; PoseWithCovariance pose; TwistWithCovariance twist; };
struct TFMessage { std::vector<TransformStamped> transforms; };

struct UVCoordinate { float u = 0, v = 0; };
struct MeshFile { std::string filename; std::vector<uint8_t> data; };
struct Marker {
  enum : int32_t { ARROW = 0, CUBE = 1, SPHERE = 2, CYLINDER = 3, LINE_STRIP = 4, LINE_LIST = 5, CUBE_LIST = 6,
                   SPHERE_LIST = 7, POINTS = 8, TEXT_VIEW_FACING = 9, MESH_RESOURCE = 10, TRIANGLE_LIST = 11 };
  enum : int32_t { ADD = 0, MODIFY = 0, DELETE = 2, DELETEALL = 3 };
  Header header;
  std::string ns;
  int32_t id = 0, type = 0, action = 0;
  Pose pose;
  Vector3 scale;
  ColorRGBA color;
  Duration lifetime;
  bool frame_locked = false;
  std::vector<Point> points;
  std::vector<ColorRGBA> colors;
  std::string texture_resource;
  CompressedImage texture;
  std::vector<UVCoordinate> uv_coordinates;
  std::string text;
  std::string mesh_resource;
  MeshFile mesh_file;
  bool mesh_use_embedded_materials = false;
};
struct MarkerArray { std::vector<Marker> markers; };

/// rcl_interfaces/msg/Log (what /rosout carries).
struct Log {
  enum : uint8_t { DEBUG = 10, INFO = 20, WARN = 30, ERROR = 40, FATAL = 50 };
  Time stamp;
  uint8_t level = 0;
  std::string name, msg, file, function;
  uint32_t line = 0;
};

/// diagnostic_msgs/msg/KeyValue, DiagnosticStatus, DiagnosticArray (what /diagnostics carries).
struct KeyValue { std::string key, value; };
struct DiagnosticStatus {
  enum : uint8_t { OK = 0, WARN = 1, ERROR = 2, STALE = 3 };
  uint8_t level = 0;
  std::string name, message, hardware_id;
  std::vector<KeyValue> values;
};
struct DiagnosticArray { Header header; std::vector<DiagnosticStatus> status; };

// ---- field lists, in wire order ----
#define ATT_ROS2_FIELDS(T, ...)                                   \
  template <class V, class M>                                     \
    requires std::is_same_v<std::remove_const_t<M>, T>            \
  void visit_fields(V& v, M& m) {                                 \
    ATT_ROS2_FOR_EACH(ATT_ROS2_VISIT_ONE, __VA_ARGS__)            \
  }
#define ATT_ROS2_VISIT_ONE(f) v(#f, m.f);
#define ATT_ROS2_FE_1(X, a) X(a)
#define ATT_ROS2_FE_2(X, a, ...) X(a) ATT_ROS2_FE_1(X, __VA_ARGS__)
#define ATT_ROS2_FE_3(X, a, ...) X(a) ATT_ROS2_FE_2(X, __VA_ARGS__)
#define ATT_ROS2_FE_4(X, a, ...) X(a) ATT_ROS2_FE_3(X, __VA_ARGS__)
#define ATT_ROS2_FE_5(X, a, ...) X(a) ATT_ROS2_FE_4(X, __VA_ARGS__)
#define ATT_ROS2_FE_6(X, a, ...) X(a) ATT_ROS2_FE_5(X, __VA_ARGS__)
#define ATT_ROS2_FE_7(X, a, ...) X(a) ATT_ROS2_FE_6(X, __VA_ARGS__)
#define ATT_ROS2_FE_8(X, a, ...) X(a) ATT_ROS2_FE_7(X, __VA_ARGS__)
#define ATT_ROS2_FE_9(X, a, ...) X(a) ATT_ROS2_FE_8(X, __VA_ARGS__)
#define ATT_ROS2_FE_10(X, a, ...) X(a) ATT_ROS2_FE_9(X, __VA_ARGS__)
#define ATT_ROS2_FE_11(X, a, ...) X(a) ATT_ROS2_FE_10(X, __VA_ARGS__)
#define ATT_ROS2_FE_12(X, a, ...) X(a) ATT_ROS2_FE_11(X, __VA_ARGS__)
#define ATT_ROS2_FE_13(X, a, ...) X(a) ATT_ROS2_FE_12(X, __VA_ARGS__)
#define ATT_ROS2_FE_14(X, a, ...) X(a) ATT_ROS2_FE_13(X, __VA_ARGS__)
#define ATT_ROS2_FE_15(X, a, ...) X(a) ATT_ROS2_FE_14(X, __VA_ARGS__)
#define ATT_ROS2_FE_16(X, a, ...) X(a) ATT_ROS2_FE_15(X, __VA_ARGS__)
#define ATT_ROS2_FE_17(X, a, ...) X(a) ATT_ROS2_FE_16(X, __VA_ARGS__)
#define ATT_ROS2_FE_18(X, a, ...) X(a) ATT_ROS2_FE_17(X, __VA_ARGS__)
#define ATT_ROS2_FE_19(X, a, ...) X(a) ATT_ROS2_FE_18(X, __VA_ARGS__)
#define ATT_ROS2_FE_20(X, a, ...) X(a) ATT_ROS2_FE_19(X, __VA_ARGS__)
#define ATT_ROS2_FE_PICK(_1, _2, _3, _4, _5, _6, _7, _8, _9, _10, _11, _12, _13, _14, _15, _16, _17, _18, _19, _20, N, ...) N
#define ATT_ROS2_FOR_EACH(X, ...)                                                                                   \
  ATT_ROS2_FE_PICK(__VA_ARGS__, ATT_ROS2_FE_20, ATT_ROS2_FE_19, ATT_ROS2_FE_18, ATT_ROS2_FE_17, ATT_ROS2_FE_16,     \
                   ATT_ROS2_FE_15, ATT_ROS2_FE_14, ATT_ROS2_FE_13, ATT_ROS2_FE_12, ATT_ROS2_FE_11, ATT_ROS2_FE_10,  \
                   ATT_ROS2_FE_9, ATT_ROS2_FE_8, ATT_ROS2_FE_7, ATT_ROS2_FE_6, ATT_ROS2_FE_5, ATT_ROS2_FE_4,        \
                   ATT_ROS2_FE_3, ATT_ROS2_FE_2, ATT_ROS2_FE_1)(X, __VA_ARGS__)

ATT_ROS2_FIELDS(Time, sec, nanosec)
ATT_ROS2_FIELDS(Duration, sec, nanosec)
ATT_ROS2_FIELDS(Header, stamp, frame_id)
ATT_ROS2_FIELDS(ColorRGBA, r, g, b, a)
ATT_ROS2_FIELDS(Point, x, y, z)
ATT_ROS2_FIELDS(Vector3, x, y, z)
ATT_ROS2_FIELDS(Quaternion, x, y, z, w)
ATT_ROS2_FIELDS(Pose, position, orientation)
ATT_ROS2_FIELDS(Transform, translation, rotation)
ATT_ROS2_FIELDS(TransformStamped, header, child_frame_id, transform)
ATT_ROS2_FIELDS(PointStamped, header, point)
ATT_ROS2_FIELDS(Twist, linear, angular)
ATT_ROS2_FIELDS(PoseWithCovariance, pose, covariance)
ATT_ROS2_FIELDS(TwistWithCovariance, twist, covariance)
ATT_ROS2_FIELDS(LaserScan, header, angle_min, angle_max, angle_increment, time_increment, scan_time, range_min,
                range_max, ranges, intensities)
ATT_ROS2_FIELDS(PointField, name, offset, datatype, count)
ATT_ROS2_FIELDS(PointCloud2, header, height, width, fields, is_bigendian, point_step, row_step, data, is_dense)
ATT_ROS2_FIELDS(CompressedImage, header, format, data)
ATT_ROS2_FIELDS(Image, header, height, width, encoding, is_bigendian, step, data)
ATT_ROS2_FIELDS(JointState, header, name, position, velocity, effort)
ATT_ROS2_FIELDS(Odometry, header, child_frame_id, pose, twist)
ATT_ROS2_FIELDS(TFMessage, transforms)
ATT_ROS2_FIELDS(UVCoordinate, u, v)
ATT_ROS2_FIELDS(MeshFile, filename, data)
ATT_ROS2_FIELDS(Marker, header, ns, id, type, action, pose, scale, color, lifetime, frame_locked, points, colors,
                texture_resource, texture, uv_coordinates, text, mesh_resource, mesh_file,
                mesh_use_embedded_materials)
ATT_ROS2_FIELDS(MarkerArray, markers)
ATT_ROS2_FIELDS(Log, stamp, level, name, msg, file, function, line)
ATT_ROS2_FIELDS(KeyValue, key, value)
ATT_ROS2_FIELDS(DiagnosticStatus, level, name, message, hardware_id, values)
ATT_ROS2_FIELDS(DiagnosticArray, header, status)

// ---- names and schemas ----
template <class T> constexpr std::string_view type_name();
#define ATT_ROS2_NAME(T, name) \
  template <> constexpr std::string_view type_name<T>() { return name; }
ATT_ROS2_NAME(Time, "builtin_interfaces/msg/Time")
ATT_ROS2_NAME(Duration, "builtin_interfaces/msg/Duration")
ATT_ROS2_NAME(Header, "std_msgs/msg/Header")
ATT_ROS2_NAME(ColorRGBA, "std_msgs/msg/ColorRGBA")
ATT_ROS2_NAME(Point, "geometry_msgs/msg/Point")
ATT_ROS2_NAME(Vector3, "geometry_msgs/msg/Vector3")
ATT_ROS2_NAME(Quaternion, "geometry_msgs/msg/Quaternion")
ATT_ROS2_NAME(Pose, "geometry_msgs/msg/Pose")
ATT_ROS2_NAME(Transform, "geometry_msgs/msg/Transform")
ATT_ROS2_NAME(TransformStamped, "geometry_msgs/msg/TransformStamped")
ATT_ROS2_NAME(PointStamped, "geometry_msgs/msg/PointStamped")
ATT_ROS2_NAME(Twist, "geometry_msgs/msg/Twist")
ATT_ROS2_NAME(PoseWithCovariance, "geometry_msgs/msg/PoseWithCovariance")
ATT_ROS2_NAME(TwistWithCovariance, "geometry_msgs/msg/TwistWithCovariance")
ATT_ROS2_NAME(LaserScan, "sensor_msgs/msg/LaserScan")
ATT_ROS2_NAME(PointField, "sensor_msgs/msg/PointField")
ATT_ROS2_NAME(PointCloud2, "sensor_msgs/msg/PointCloud2")
ATT_ROS2_NAME(CompressedImage, "sensor_msgs/msg/CompressedImage")
ATT_ROS2_NAME(Image, "sensor_msgs/msg/Image")
ATT_ROS2_NAME(JointState, "sensor_msgs/msg/JointState")
ATT_ROS2_NAME(Odometry, "nav_msgs/msg/Odometry")
ATT_ROS2_NAME(TFMessage, "tf2_msgs/msg/TFMessage")
ATT_ROS2_NAME(UVCoordinate, "visualization_msgs/msg/UVCoordinate")
ATT_ROS2_NAME(MeshFile, "visualization_msgs/msg/MeshFile")
ATT_ROS2_NAME(Marker, "visualization_msgs/msg/Marker")
ATT_ROS2_NAME(MarkerArray, "visualization_msgs/msg/MarkerArray")
ATT_ROS2_NAME(Log, "rcl_interfaces/msg/Log")
ATT_ROS2_NAME(KeyValue, "diagnostic_msgs/msg/KeyValue")
ATT_ROS2_NAME(DiagnosticStatus, "diagnostic_msgs/msg/DiagnosticStatus")
ATT_ROS2_NAME(DiagnosticArray, "diagnostic_msgs/msg/DiagnosticArray")
#undef ATT_ROS2_NAME

/// The ros2msg schema text of a type by name ("sensor_msgs/msg/LaserScan"): its .msg,
/// then for each dependency a line of 80 '=', "MSG: pkg/Type" and that .msg. Empty if the
/// type is not one of the above.
std::string_view schema_text(std::string_view type_name);
template <class T> std::string_view schema_text() { return schema_text(type_name<T>()); }
/// Every type name schema_text() knows.
std::vector<std::string_view> known_types();

// ---- the codec ----
#define ATT_ROS2_CODEC(T)                                  \
  void encode(const T& msg, std::vector<uint8_t>& out);    \
  void decode(const uint8_t* data, size_t size, T& msg);
ATT_ROS2_CODEC(Time)
ATT_ROS2_CODEC(Duration)
ATT_ROS2_CODEC(Header)
ATT_ROS2_CODEC(ColorRGBA)
ATT_ROS2_CODEC(Point)
ATT_ROS2_CODEC(Vector3)
ATT_ROS2_CODEC(Quaternion)
ATT_ROS2_CODEC(Pose)
ATT_ROS2_CODEC(Transform)
ATT_ROS2_CODEC(TransformStamped)
ATT_ROS2_CODEC(PointStamped)
ATT_ROS2_CODEC(Twist)
ATT_ROS2_CODEC(PoseWithCovariance)
ATT_ROS2_CODEC(TwistWithCovariance)
ATT_ROS2_CODEC(LaserScan)
ATT_ROS2_CODEC(PointField)
ATT_ROS2_CODEC(PointCloud2)
ATT_ROS2_CODEC(CompressedImage)
ATT_ROS2_CODEC(Image)
ATT_ROS2_CODEC(JointState)
ATT_ROS2_CODEC(Odometry)
ATT_ROS2_CODEC(TFMessage)
ATT_ROS2_CODEC(UVCoordinate)
ATT_ROS2_CODEC(MeshFile)
ATT_ROS2_CODEC(Marker)
ATT_ROS2_CODEC(MarkerArray)
ATT_ROS2_CODEC(Log)
ATT_ROS2_CODEC(KeyValue)
ATT_ROS2_CODEC(DiagnosticStatus)
ATT_ROS2_CODEC(DiagnosticArray)
#undef ATT_ROS2_CODEC

}  // namespace att::ros2msg
