#include "drivers/ros2msg/convert.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace att::ros2msg {
namespace {

[[noreturn]] void fail(std::string_view type, const std::string& what) {
  throw ConvertError(std::string(type) + ": " + what);
}

void header_to_ros(const hal::SampleHeader& h, Header& out, std::string_view frame_id) {
  out.stamp = to_ros_time(h.stamp);
  out.frame_id = frame_id.empty() ? h.frame_id.str() : std::string(frame_id);
}
void header_to_hal(const Header& h, hal::SampleHeader& out) {
  out.stamp = to_hal_time(h.stamp);
  out.frame_id = h.frame_id;
}

double yaw_of(const Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

float get_f32(const uint8_t* p) {
  float v;
  std::memcpy(&v, p, 4);
  return v;
}

// Offset of a float32 field of a PointCloud2, or -1 if absent.
long float_field(const PointCloud2& c, std::string_view name) {
  for (const auto& f : c.fields) {
    if (f.name != name) continue;
    if (f.datatype != PointField::FLOAT32 || f.count != 1)
      fail("sensor_msgs/msg/PointCloud2", "field " + f.name + " is not one float32");
    if (f.offset + 4 > c.point_step)
      fail("sensor_msgs/msg/PointCloud2", "field " + f.name + " lies past point_step " + std::to_string(c.point_step));
    return f.offset;
  }
  return -1;
}

// Least squares a, b in y = a * x + b.
bool fit_line(double sx, double sy, double sxx, double sxy, double n, double& a, double& b) {
  double den = n * sxx - sx * sx;
  if (n < 2 || std::abs(den) < 1e-12 * std::max(1.0, n * sxx)) return false;
  a = (n * sxy - sx * sy) / den;
  b = (sy - a * sx) / n;
  return true;
}

void check_image(const Image& im, std::size_t bytes_per_pixel, std::string_view what) {
  if (im.is_bigendian) fail("sensor_msgs/msg/Image", std::string(what) + ": big-endian data is not supported");
  const std::size_t row = static_cast<std::size_t>(im.width) * bytes_per_pixel;
  if (im.step < row) fail("sensor_msgs/msg/Image", std::string(what) + ": step " + std::to_string(im.step) + " < width * " + std::to_string(bytes_per_pixel));
  if (im.data.size() < static_cast<std::size_t>(im.step) * im.height)
    fail("sensor_msgs/msg/Image", std::string(what) + ": " + std::to_string(im.data.size()) + " bytes < step * height = " +
                                      std::to_string(static_cast<std::size_t>(im.step) * im.height));
}

// One pixel of a single-channel image as float; scale applied to integer encodings.
struct Mono {
  const Image* im = nullptr;
  int kind = 0;  // 1 f32, 2 u16, 3 u8
  float scale = 1.f;
  float at(std::size_t u, std::size_t v) const {
    const uint8_t* p = im->data.data() + v * im->step;
    if (kind == 1) return get_f32(p + 4 * u);
    if (kind == 2) {
      uint16_t x;
      std::memcpy(&x, p + 2 * u, 2);
      return static_cast<float>(x) * scale;
    }
    return static_cast<float>(p[u]) * scale;
  }
};

Mono mono_of(const Image& im, std::string_view what, bool depth) {
  Mono m{&im};
  if (im.encoding == "32FC1") {
    m.kind = 1;
  } else if (im.encoding == "16UC1" || im.encoding == "mono16") {
    m.kind = 2;
    m.scale = depth ? 1e-3f : 1.f;
  } else if (!depth && im.encoding == "mono8") {
    m.kind = 3;
  } else {
    fail("sensor_msgs/msg/Image", std::string(what) + ": encoding '" + im.encoding + "' is not one of " +
                                      (depth ? "32FC1, 16UC1, mono16" : "32FC1, 16UC1, mono16, mono8"));
  }
  check_image(im, m.kind == 1 ? 4 : m.kind == 2 ? 2 : 1, what);
  return m;
}

void set_size(hal::Intrinsics& k, const hal::Intrinsics& given, int w, int h) {
  k = given;
  k.width = w;
  k.height = h;
}

}  // namespace

Time to_ros_time(hal::Time t) {
  const int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  if (ns <= 0) return {};
  return {static_cast<int32_t>(ns / 1000000000), static_cast<uint32_t>(ns % 1000000000)};
}

hal::Time to_hal_time(const Time& t) {
  return hal::Time(std::chrono::nanoseconds(static_cast<int64_t>(t.sec) * 1000000000 + t.nanosec));
}

// ---- LaserScan ----
void to_ros(const hal::LaserScan& in, LaserScan& out, std::string_view frame_id) {
  header_to_ros(in.header, out.header, frame_id);
  const std::size_t n = in.ranges_m.size();
  out.angle_min = in.angle_min_rad;
  out.angle_increment = in.angle_increment_rad;
  out.angle_max = n ? in.angle(n - 1) : in.angle_min_rad;
  out.time_increment = in.time_increment_s;
  out.scan_time = in.time_increment_s * static_cast<float>(n);
  out.range_min = in.range_min_m;
  out.range_max = in.range_max_m;
  out.ranges = in.ranges_m;
  out.intensities = in.intensities;
}

void to_hal(const LaserScan& in, hal::LaserScan& out) {
  if (!in.intensities.empty() && in.intensities.size() != in.ranges.size())
    fail("sensor_msgs/msg/LaserScan", std::to_string(in.intensities.size()) + " intensities for " +
                                          std::to_string(in.ranges.size()) + " ranges");
  if (!std::isfinite(in.angle_min) || !std::isfinite(in.angle_increment))
    fail("sensor_msgs/msg/LaserScan", "angle_min or angle_increment is not finite");
  header_to_hal(in.header, out.header);
  out.angle_min_rad = in.angle_min;
  out.angle_increment_rad = in.angle_increment;
  out.range_min_m = in.range_min;
  out.range_max_m = in.range_max;
  out.time_increment_s = in.time_increment;
  out.ranges_m = in.ranges;
  out.intensities = in.intensities;
}

// ---- Odometry ----
void to_ros(const hal::Odometry& in, Odometry& out, const OdomFrames& frames) {
  header_to_ros(in.header, out.header, frames.odom);
  out.child_frame_id = frames.base;
  out.pose = {};
  out.pose.pose.position = {in.x_m, in.y_m, 0.0};
  out.pose.pose.orientation = {0.0, 0.0, std::sin(in.yaw_rad / 2), std::cos(in.yaw_rad / 2)};
  out.twist = {};
  out.twist.twist.linear = {in.vx_m_s, in.vy_m_s, 0.0};
  out.twist.twist.angular = {0.0, 0.0, in.wz_rad_s};
}

void to_hal(const Odometry& in, hal::Odometry& out) {
  const Quaternion& q = in.pose.pose.orientation;
  if (!std::isfinite(q.x + q.y + q.z + q.w) || q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-12)
    fail("nav_msgs/msg/Odometry", "orientation is not a quaternion");
  header_to_hal(in.header, out.header);
  out.x_m = in.pose.pose.position.x;
  out.y_m = in.pose.pose.position.y;
  out.yaw_rad = yaw_of(q);
  out.vx_m_s = in.twist.twist.linear.x;
  out.vy_m_s = in.twist.twist.linear.y;
  out.wz_rad_s = in.twist.twist.angular.z;
}

// ---- ToF ----
void to_ros(const hal::TofFrame& in, PointCloud2& out, std::string_view frame_id) {
  header_to_ros(in.header, out.header, frame_id);
  const hal::Intrinsics& k = in.intrinsics;
  const std::size_t w = static_cast<std::size_t>(k.width), h = static_cast<std::size_t>(k.height);
  out.height = static_cast<uint32_t>(h);
  out.width = static_cast<uint32_t>(w);
  out.fields.resize(4);
  const char* names[4] = {"x", "y", "z", "intensity"};
  for (uint32_t i = 0; i < 4; ++i) out.fields[i] = {names[i], 4 * i, PointField::FLOAT32, 1};
  out.is_bigendian = false;
  out.point_step = 16;
  out.row_step = static_cast<uint32_t>(16 * w);
  out.data.resize(16 * w * h);
  out.is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const bool has_amp = in.amplitude.size() == w * h;
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const std::size_t i = v * w + u;
      float p[4] = {nan, nan, nan, has_amp ? in.amplitude[i] : 0.f};
      const float z = i < in.depth_m.size() ? in.depth_m[i] : 0.f;
      if (z > 0.f && std::isfinite(z) && k.fx != 0 && k.fy != 0) {
        p[0] = static_cast<float>((static_cast<double>(u) - k.cx) * z / k.fx);
        p[1] = static_cast<float>((static_cast<double>(v) - k.cy) * z / k.fy);
        p[2] = z;
      }
      std::memcpy(out.data.data() + 16 * i, p, 16);
    }
  }
}

void to_hal(const PointCloud2& in, hal::TofFrame& out, const TofOptions& opt) {
  constexpr std::string_view T = "sensor_msgs/msg/PointCloud2";
  if (in.is_bigendian) fail(T, "big-endian data is not supported");
  if (in.height < 2) fail(T, "an unorganised cloud (height " + std::to_string(in.height) + ") cannot become a ToF frame");
  const long ox = float_field(in, "x"), oy = float_field(in, "y"), oz = float_field(in, "z");
  if (ox < 0 || oy < 0 || oz < 0) fail(T, "no float32 x, y and z fields");
  long oi = float_field(in, "intensity");
  const std::size_t w = in.width, h = in.height;
  if (in.row_step < w * in.point_step) fail(T, "row_step " + std::to_string(in.row_step) + " < width * point_step");
  if (in.data.size() < static_cast<std::size_t>(in.row_step) * h)
    fail(T, std::to_string(in.data.size()) + " bytes < row_step * height");
  header_to_hal(in.header, out.header);
  out.depth_m.assign(w * h, 0.f);
  out.amplitude.assign(w * h, 0.f);
  double su = 0, sxu = 0, sxx = 0, sv = 0, syv = 0, syy = 0, sx = 0, sy = 0, n = 0;
  for (std::size_t v = 0; v < h; ++v) {
    const uint8_t* row = in.data.data() + v * in.row_step;
    for (std::size_t u = 0; u < w; ++u) {
      const uint8_t* p = row + u * in.point_step;
      const float z = get_f32(p + oz);
      if (oi >= 0) out.amplitude[v * w + u] = get_f32(p + oi);
      if (!(z > 0.f) || !std::isfinite(z)) continue;
      out.depth_m[v * w + u] = z;
      const double a = get_f32(p + ox) / z, b = get_f32(p + oy) / z;
      sx += a, sxx += a * a, sxu += a * static_cast<double>(u), su += static_cast<double>(u);
      sy += b, syy += b * b, syv += b * static_cast<double>(v), sv += static_cast<double>(v);
      n += 1;
    }
  }
  if (opt.intrinsics) {
    set_size(out.intrinsics, *opt.intrinsics, static_cast<int>(w), static_cast<int>(h));
  } else {
    hal::Intrinsics k;
    k.width = static_cast<int>(w);
    k.height = static_cast<int>(h);
    if (!fit_line(sx, su, sxx, sxu, n, k.fx, k.cx) || !fit_line(sy, sv, syy, syv, n, k.fy, k.cy))
      fail(T, "too few valid points to fit the intrinsics (give them in the config)");
    out.intrinsics = k;
  }
  out.amplitude_max = opt.amplitude_max;
}

void to_ros_depth(const hal::TofFrame& in, Image& depth, Image& intensity, std::string_view frame_id) {
  const std::size_t w = static_cast<std::size_t>(in.intrinsics.width), h = static_cast<std::size_t>(in.intrinsics.height);
  for (Image* im : {&depth, &intensity}) {
    header_to_ros(in.header, im->header, frame_id);
    im->width = static_cast<uint32_t>(w);
    im->height = static_cast<uint32_t>(h);
    im->encoding = "32FC1";
    im->is_bigendian = 0;
    im->step = static_cast<uint32_t>(4 * w);
    im->data.assign(4 * w * h, 0);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < w * h; ++i) {
    float d = i < in.depth_m.size() ? in.depth_m[i] : 0.f;
    if (!(d > 0.f) || !std::isfinite(d)) d = nan;
    const float a = i < in.amplitude.size() ? in.amplitude[i] : 0.f;
    std::memcpy(depth.data.data() + 4 * i, &d, 4);
    std::memcpy(intensity.data.data() + 4 * i, &a, 4);
  }
}

void to_hal(const Image& depth, const Image* intensity, const hal::Intrinsics& intrinsics, hal::TofFrame& out,
            float amplitude_max) {
  const Mono d = mono_of(depth, "depth", true);
  Mono a;
  if (intensity) {
    a = mono_of(*intensity, "intensity", false);
    if (intensity->width != depth.width || intensity->height != depth.height)
      fail("sensor_msgs/msg/Image", "intensity " + std::to_string(intensity->width) + "x" + std::to_string(intensity->height) +
                                        " differs from depth " + std::to_string(depth.width) + "x" + std::to_string(depth.height));
  }
  const std::size_t w = depth.width, h = depth.height;
  header_to_hal(depth.header, out.header);
  set_size(out.intrinsics, intrinsics, static_cast<int>(w), static_cast<int>(h));
  out.depth_m.resize(w * h);
  out.amplitude.assign(w * h, 0.f);
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const float z = d.at(u, v);
      out.depth_m[v * w + u] = (z > 0.f && std::isfinite(z)) ? z : 0.f;
      if (intensity) out.amplitude[v * w + u] = a.at(u, v);
    }
  }
  out.amplitude_max = amplitude_max;
}

// ---- colour ----
void to_ros(const hal::ColourImage& in, Image& out, std::string_view frame_id) {
  header_to_ros(in.header, out.header, frame_id);
  const std::size_t w = static_cast<std::size_t>(in.intrinsics.width), h = static_cast<std::size_t>(in.intrinsics.height);
  if (in.bgr.size() != 3 * w * h)
    fail("hal::ColourImage", std::to_string(in.bgr.size()) + " bytes for " + std::to_string(w) + "x" + std::to_string(h) + " BGR");
  out.width = static_cast<uint32_t>(w);
  out.height = static_cast<uint32_t>(h);
  out.encoding = "bgr8";
  out.is_bigendian = 0;
  out.step = static_cast<uint32_t>(3 * w);
  out.data = in.bgr;
}

void to_hal(const Image& in, hal::ColourImage& out, const hal::Intrinsics& intrinsics) {
  int channels = 0, order = 0;  // order 0: BGR, 1: RGB
  if (in.encoding == "bgr8") channels = 3;
  else if (in.encoding == "rgb8") channels = 3, order = 1;
  else if (in.encoding == "bgra8") channels = 4;
  else if (in.encoding == "rgba8") channels = 4, order = 1;
  else if (in.encoding == "mono8") channels = 1;
  else fail("sensor_msgs/msg/Image", "colour encoding '" + in.encoding + "' is not one of bgr8, rgb8, bgra8, rgba8, mono8");
  check_image(in, static_cast<std::size_t>(channels), "colour");
  const std::size_t w = in.width, h = in.height;
  header_to_hal(in.header, out.header);
  set_size(out.intrinsics, intrinsics, static_cast<int>(w), static_cast<int>(h));
  out.bgr.resize(3 * w * h);
  for (std::size_t v = 0; v < h; ++v) {
    const uint8_t* row = in.data.data() + v * in.step;
    uint8_t* dst = out.bgr.data() + 3 * w * v;
    if (channels == 3 && order == 0) {
      std::memcpy(dst, row, 3 * w);
      continue;
    }
    for (std::size_t u = 0; u < w; ++u) {
      const uint8_t* p = row + u * static_cast<std::size_t>(channels);
      if (channels == 1) {
        dst[3 * u] = dst[3 * u + 1] = dst[3 * u + 2] = p[0];
      } else {
        dst[3 * u] = p[order ? 2 : 0];
        dst[3 * u + 1] = p[1];
        dst[3 * u + 2] = p[order ? 0 : 2];
      }
    }
  }
}

void to_ros(const hal::ColourImage& in, CompressedImage& out, int quality, std::string_view frame_id) {
  header_to_ros(in.header, out.header, frame_id);
  const int w = in.intrinsics.width, h = in.intrinsics.height;
  if (w <= 0 || h <= 0 || in.bgr.size() != 3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
    fail("hal::ColourImage", std::to_string(in.bgr.size()) + " bytes for " + std::to_string(w) + "x" + std::to_string(h) + " BGR");
  const cv::Mat m(h, w, CV_8UC3, const_cast<uint8_t*>(in.bgr.data()));
  out.format = "jpeg";
  if (!cv::imencode(".jpg", m, out.data, {cv::IMWRITE_JPEG_QUALITY, quality < 1 ? 1 : quality > 100 ? 100 : quality}))
    fail("sensor_msgs/msg/CompressedImage", "JPEG encoding failed");
}

void to_hal(const CompressedImage& in, hal::ColourImage& out, const hal::Intrinsics& intrinsics) {
  constexpr std::string_view T = "sensor_msgs/msg/CompressedImage";
  if (in.data.empty()) fail(T, "no data");
  cv::Mat m;
  try {
    m = cv::imdecode(cv::Mat(1, static_cast<int>(in.data.size()), CV_8UC1, const_cast<uint8_t*>(in.data.data())),
                     cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    fail(T, std::string("cannot decode (format '") + in.format + "'): " + e.what());
  }
  if (m.empty() || m.type() != CV_8UC3) fail(T, "cannot decode the data as JPEG or PNG (format '" + in.format + "')");
  header_to_hal(in.header, out.header);
  set_size(out.intrinsics, intrinsics, m.cols, m.rows);
  const std::size_t row = 3 * static_cast<std::size_t>(m.cols);
  out.bgr.resize(row * static_cast<std::size_t>(m.rows));
  for (int v = 0; v < m.rows; ++v) std::memcpy(out.bgr.data() + row * static_cast<std::size_t>(v), m.ptr(v), row);
}

// ---- joints ----
void to_ros(const hal::JointStates& in, JointState& out, std::string_view frame_id, const JointNames& names) {
  header_to_ros(in.header, out.header, frame_id);
  out.name.clear();
  out.position.clear();
  out.velocity.clear();
  out.effort.clear();
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    if (!in.valid[j]) continue;
    out.name.emplace_back(names[j]);
    out.position.push_back(in.position_rad[j]);
    out.velocity.push_back(in.velocity_rad_s[j]);
  }
}

void to_hal(const JointState& in, hal::JointStates& out, const JointNames& names) {
  constexpr std::string_view T = "sensor_msgs/msg/JointState";
  if (in.position.size() != in.name.size())
    fail(T, std::to_string(in.position.size()) + " positions for " + std::to_string(in.name.size()) + " names");
  if (!in.velocity.empty() && in.velocity.size() != in.name.size())
    fail(T, std::to_string(in.velocity.size()) + " velocities for " + std::to_string(in.name.size()) + " names");
  header_to_hal(in.header, out.header);
  out.valid = {};
  out.position_rad = {};
  out.velocity_rad_s = {};
  for (std::size_t i = 0; i < in.name.size(); ++i) {
    for (std::size_t j = 0; j < hal::kJointCount; ++j) {
      if (in.name[i] != names[j]) continue;
      out.valid[j] = true;
      out.position_rad[j] = in.position[i];
      out.velocity_rad_s[j] = in.velocity.empty() ? 0.0 : in.velocity[i];
    }
  }
}

}  // namespace att::ros2msg
