// ToF renderer against geometry (depth, 1/r^2, incidence, mixed pixels, invalid
// pixels, noise) and against OpenCV's Haar cascades on the amplitude image.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <string>

#include "drivers/sim/render.hpp"

namespace att::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kCascadeDir = "/usr/share/opencv4/haarcascades/";

// Camera at `pos` looking along world +x (optical z = world x, x = -y, y = -z).
Eigen::Isometry3d camera_at(const Eigen::Vector3d& pos) {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = pos;
  return T;
}

// A wall whose camera-facing surface is the plane x = distance (optionally turned about
// the vertical axis through the image centre point (distance, 0, 1.5)).
Box wall(double distance, float reflectivity, double yaw = 0.0) {
  Box b;
  b.pose = Eigen::Translation3d(distance, 0, 1.5) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
           Eigen::Translation3d(0.05, 0, 0);
  b.half_extents_m = Eigen::Vector3d(0.05, 20, 20);
  b.material.reflectivity = reflectivity;
  return b;
}

Scene wall_scene(double distance, float reflectivity, double yaw = 0.0) {
  Scene s;
  s.has_floor = false;
  s.boxes.push_back(wall(distance, reflectivity, yaw));
  return s;
}

const Eigen::Isometry3d kCam = camera_at({0, 0, 1.5});

struct Stats {
  double mean = 0, sd = 0;
  int n = 0;
};
// Depth statistics over the central w x h window (valid pixels only).
Stats depth_stats(const hal::TofFrame& f, int half_w, int half_h) {
  const int W = f.intrinsics.width, H = f.intrinsics.height;
  double s = 0, s2 = 0;
  int n = 0;
  for (int v = H / 2 - half_h; v < H / 2 + half_h; ++v)
    for (int u = W / 2 - half_w; u < W / 2 + half_w; ++u) {
      if (!f.valid(u, v)) continue;
      const double d = f.depth_m[static_cast<std::size_t>(v) * W + u];
      s += d;
      s2 += d * d;
      ++n;
    }
  Stats st;
  st.n = n;
  if (n) {
    st.mean = s / n;
    st.sd = std::sqrt(std::max(0.0, s2 / n - st.mean * st.mean));
  }
  return st;
}

double mean_amplitude(const hal::TofFrame& f, int half) {
  const int W = f.intrinsics.width, H = f.intrinsics.height;
  double s = 0;
  int n = 0;
  for (int v = H / 2 - half; v < H / 2 + half; ++v)
    for (int u = W / 2 - half; u < W / 2 + half; ++u) {
      s += f.amplitude[static_cast<std::size_t>(v) * W + u];
      ++n;
    }
  return s / n;
}

TEST(RenderTof, Sr4000Intrinsics) {
  hal::TofFrame f;
  render_tof(wall_scene(2.0, 0.5f), kCam, TofProfile{}, 1, f);
  EXPECT_EQ(f.intrinsics.width, 176);
  EXPECT_EQ(f.intrinsics.height, 144);
  EXPECT_NEAR(f.intrinsics.fx, 88.0 / std::tan(21.8 * kPi / 180), 1e-9);
  EXPECT_NEAR(f.intrinsics.fy, 72.0 / std::tan(17.3 * kPi / 180), 1e-9);
  EXPECT_DOUBLE_EQ(f.intrinsics.cx, 87.5);
  EXPECT_DOUBLE_EQ(f.intrinsics.cy, 71.5);
  EXPECT_EQ(f.depth_m.size(), 176u * 144u);
  EXPECT_EQ(f.amplitude.size(), 176u * 144u);
}

TEST(RenderTof, ModernProfileSize) {
  TofProfile p;
  p.width = 512;
  p.height = 424;
  p.hfov_deg = 70;
  p.vfov_deg = 60;
  hal::TofFrame f;
  render_tof(wall_scene(2.0, 0.5f), kCam, p, 1, f);
  EXPECT_EQ(f.depth_m.size(), 512u * 424u);
  EXPECT_NEAR(f.intrinsics.fx, 256.0 / std::tan(35 * kPi / 180), 1e-9);
  EXPECT_NEAR(depth_stats(f, 200, 150).mean, 2.0, 0.002);
}

TEST(RenderTof, WallDepthIsZEverywhere) {
  for (double d : {1.0, 2.0, 3.0}) {
    hal::TofFrame f;
    render_tof(wall_scene(d, 0.5f), kCam, TofProfile{}, 5, f);
    // noise sd at the image centre: 5 mm * d^2 (reflectivity 0.5, normal incidence)
    const double sd = 0.005 * d * d;
    int valid = 0, within = 0;
    for (int v = 0; v < 144; ++v)
      for (int u = 0; u < 176; ++u) {
        if (!f.valid(u, v)) continue;
        ++valid;
        // corners: range up to 1.22 d and incidence ~35 deg: allow 5 sd of the worst case
        within += std::abs(f.depth_m[static_cast<std::size_t>(v) * 176 + u] - d) < 5 * sd * 1.22 * 1.22 * 1.3;
      }
    EXPECT_EQ(valid, 176 * 144) << d;
    EXPECT_EQ(within, valid) << d;
    const Stats st = depth_stats(f, 20, 20);
    EXPECT_NEAR(st.mean, d, 3 * sd / std::sqrt(st.n) + 1e-4) << d;
    EXPECT_NEAR(st.sd, sd, 0.25 * sd) << d;
  }
}

TEST(RenderTof, NoiseGrowsWithDistanceAndFallsWithAmplitude) {
  hal::TofFrame f;
  render_tof(wall_scene(1.0, 0.5f), kCam, TofProfile{}, 9, f);
  const double sd1 = depth_stats(f, 10, 10).sd;
  render_tof(wall_scene(3.0, 0.5f), kCam, TofProfile{}, 9, f);
  const double sd3 = depth_stats(f, 10, 10).sd;
  EXPECT_NEAR(sd3 / sd1, 9.0, 2.0);  // r^2
  render_tof(wall_scene(2.0, 0.8f), kCam, TofProfile{}, 9, f);
  const double sd_bright = depth_stats(f, 10, 10).sd;
  render_tof(wall_scene(2.0, 0.2f), kCam, TofProfile{}, 9, f);
  const double sd_dark = depth_stats(f, 10, 10).sd;
  EXPECT_NEAR(sd_dark / sd_bright, 2.0, 0.35);  // 1 / sqrt(amplitude): sqrt(0.8 / 0.2)
}

TEST(RenderTof, AmplitudeFallsWithInverseSquareRange) {
  hal::TofFrame f;
  render_tof(wall_scene(1.0, 0.5f), kCam, TofProfile{}, 2, f);
  const double a1 = mean_amplitude(f, 4);
  render_tof(wall_scene(2.0, 0.5f), kCam, TofProfile{}, 2, f);
  const double a2 = mean_amplitude(f, 4);
  EXPECT_NEAR(a1 / a2, 4.0, 0.1);
  EXPECT_NEAR(a1, 0.5, 0.02);  // reflectivity 0.5 at 1 m, normal incidence
}

TEST(RenderTof, AmplitudeFallsWithIncidenceAngle) {
  hal::TofFrame f;
  render_tof(wall_scene(2.0, 0.5f), kCam, TofProfile{}, 2, f);
  const double a0 = mean_amplitude(f, 2);
  render_tof(wall_scene(2.0, 0.5f, 60 * kPi / 180), kCam, TofProfile{}, 2, f);
  const double a60 = mean_amplitude(f, 2);
  // the central pixels still see the wall at ~2 m; cos 60 = 0.5
  EXPECT_NEAR(a60 / a0, 0.5, 0.03);
}

TEST(RenderTof, MixedPixelsAtDepthEdgeOnly) {
  // A 0.5 m box, front face at 1.5 m, in front of a wall at 3 m.
  Scene s = wall_scene(3.0, 0.5f);
  Box box;
  box.pose = Eigen::Isometry3d(Eigen::Translation3d(1.75, 0, 1.5));
  box.half_extents_m = Eigen::Vector3d(0.25, 0.25, 0.25);
  box.material.reflectivity = 0.5f;
  s.boxes.push_back(box);
  hal::TofFrame f;
  render_tof(s, kCam, TofProfile{}, 11, f);
  const double fx = f.intrinsics.fx, fy = f.intrinsics.fy, cx = f.intrinsics.cx, cy = f.intrinsics.cy;
  const double u0 = cx - fx * 0.25 / 1.5, u1 = cx + fx * 0.25 / 1.5;  // front face outline
  const double v0 = cy - fy * 0.25 / 1.5, v1 = cy + fy * 0.25 / 1.5;
  int mixed = 0, mixed_off_edge = 0, valid = 0;
  for (int v = 0; v < 144; ++v)
    for (int u = 0; u < 176; ++u) {
      if (!f.valid(u, v)) continue;
      ++valid;
      const double d = f.depth_m[static_cast<std::size_t>(v) * 176 + u];
      // strictly between foreground (1.5 m, sd 1.1 cm) and background (3 m, sd 4.5 cm)
      if (d > 1.6 && d < 2.8) {
        ++mixed;
        const bool near_outline = (u > u0 - 1.5 && u < u1 + 1.5 && v > v0 - 1.5 && v < v1 + 1.5) &&
                                  !(u > u0 + 1.5 && u < u1 - 1.5 && v > v0 + 1.5 && v < v1 - 1.5);
        mixed_off_edge += !near_outline;
      }
    }
  EXPECT_EQ(valid, 176 * 144);
  // The outline is ~4 x 37 px long; a good part of its pixels straddle the edge.
  EXPECT_GT(mixed, 40);
  EXPECT_EQ(mixed_off_edge, 0);

  // Flat wall (also slanted): no pixel far from the plane.
  for (double yaw : {0.0, 0.8}) {
    render_tof(wall_scene(3.0, 0.5f, yaw), kCam, TofProfile{}, 11, f);
    int outliers = 0;
    for (int v = 0; v < 144; ++v)
      for (int u = 0; u < 176; ++u) {
        // expected z on the plane through (3, 0, 1.5) with normal (-cos yaw, -sin yaw, 0)
        const double xp = (u - cx) / fx;  // optical x = -world y
        const double c = std::cos(yaw), sn = std::sin(yaw);
        const double z = 3.0 * c / (c - sn * xp);
        const double d = f.depth_m[static_cast<std::size_t>(v) * 176 + u];
        const double sd = 0.005 * z * z * 3;  // generous: slant and range
        outliers += f.valid(u, v) && std::abs(d - z) > 6 * sd;
      }
    EXPECT_EQ(outliers, 0) << yaw;
  }
}

TEST(RenderTof, InvalidWhereSignalWeakOrBeyondRange) {
  hal::TofFrame f;
  render_tof(wall_scene(2.0, 0.001f), kCam, TofProfile{}, 3, f);  // amplitude 0.00025 < 0.02
  int valid = 0;
  for (int v = 0; v < 144; ++v)
    for (int u = 0; u < 176; ++u) valid += f.valid(u, v);
  EXPECT_EQ(valid, 0);

  render_tof(wall_scene(6.0, 1.0f), kCam, TofProfile{}, 3, f);  // beyond 5 m: dropped (no wrap)
  valid = 0;
  for (int v = 0; v < 144; ++v)
    for (int u = 0; u < 176; ++u) valid += f.valid(u, v);
  EXPECT_EQ(valid, 0);
  EXPECT_GT(mean_amplitude(f, 4), 0.0);  // the amplitude is still reported

  // 4.5 m, bright: centre valid (r < 5 m), corners (r ~ 5.5 m) invalid
  render_tof(wall_scene(4.5, 1.0f), kCam, TofProfile{}, 3, f);
  EXPECT_TRUE(f.valid(88, 72));
  EXPECT_FALSE(f.valid(0, 0));
  EXPECT_FALSE(f.valid(175, 143));

  // nothing in view: invalid, zero amplitude
  Scene empty;
  empty.has_floor = false;
  render_tof(empty, kCam, TofProfile{}, 3, f);
  EXPECT_FALSE(f.valid(88, 72));
  EXPECT_EQ(f.amplitude[72 * 176 + 88], 0.f);
}

TEST(RenderTof, DeterministicFromSeed) {
  Scene s = wall_scene(2.5, 0.5f);
  s.has_floor = true;
  Ellipsoid e;
  e.pose = Eigen::Isometry3d(Eigen::Translation3d(1.5, 0.2, 1.4));
  e.radii_m = Eigen::Vector3d(0.15, 0.2, 0.3);
  s.ellipsoids.push_back(e);
  hal::TofFrame a, b, c;
  render_tof(s, kCam, TofProfile{}, 77, a);
  render_tof(s, kCam, TofProfile{}, 77, b);
  render_tof(s, kCam, TofProfile{}, 78, c);
  EXPECT_EQ(0, std::memcmp(a.depth_m.data(), b.depth_m.data(), a.depth_m.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.amplitude.data(), b.amplitude.data(), a.amplitude.size() * sizeof(float)));
  EXPECT_NE(0, std::memcmp(a.depth_m.data(), c.depth_m.data(), a.depth_m.size() * sizeof(float)));
}

// ------------------------------------------------------------------ faces ----

Texture to_texture(const cv::Mat& bgr) {
  Texture t;
  t.width = bgr.cols;
  t.height = bgr.rows;
  t.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
  return t;
}

// Face crop located with the cascade itself (see render_colour_test.cpp).
Texture face_texture(const std::string& file, const std::string& cascade) {
  cv::Mat img = cv::imread(std::string(ATT_SOURCE_ROOT) + "/tests/data/faces/" + file, cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << file;
  cv::CascadeClassifier cc(kCascadeDir + cascade);
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Rect> faces;
  cc.detectMultiScale(grey, faces, 1.1, 3);
  EXPECT_FALSE(faces.empty()) << file;
  if (faces.empty()) return {};
  const cv::Rect f = *std::max_element(faces.begin(), faces.end(), [](auto& a, auto& b) { return a.area() < b.area(); });
  const Ellipsoid defaults;
  const double w = 1.1 * f.width, h = w * defaults.face_height_m / defaults.face_width_m;
  const double cx = f.x + 0.5 * f.width, cy = f.y + 0.45 * f.height;
  cv::Rect crop(static_cast<int>(cx - w / 2), static_cast<int>(cy - h / 2), static_cast<int>(w), static_cast<int>(h));
  crop &= cv::Rect(0, 0, img.cols, img.rows);
  cv::Mat c = img(crop).clone();
  const double s = 256.0 / std::max(c.cols, c.rows);
  if (s < 1) cv::resize(c, c, cv::Size(), s, s, cv::INTER_AREA);
  return to_texture(c);
}

Scene head_scene(double distance, double yaw, const Texture* face) {
  Scene s;
  s.boxes.push_back(wall(distance + 1.5, 0.6f));
  Ellipsoid head;
  head.pose = Eigen::Translation3d(distance, 0, 1.5) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  head.radii_m = Eigen::Vector3d(0.1, 0.08, 0.115);
  head.material.colour = {30, 40, 50};
  head.material.reflectivity = 0.6f;
  head.face_texture = face;
  s.ellipsoids.push_back(head);
  Ellipsoid torso;
  torso.pose = Eigen::Translation3d(distance, 0, 1.05) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  torso.radii_m = Eigen::Vector3d(0.13, 0.2, 0.32);
  torso.material.reflectivity = 0.5f;
  s.ellipsoids.push_back(torso);
  return s;
}

// The amplitude image as the pointing pipeline would feed Viola-Jones: scaled to 8 bit
// (full scale = the image's maximum) and upsampled by `scale` (bilinear).
cv::Mat amplitude_u8(const hal::TofFrame& f, double scale) {
  cv::Mat a(f.intrinsics.height, f.intrinsics.width, CV_32F, const_cast<float*>(f.amplitude.data()));
  double mx = 0;
  cv::minMaxLoc(a, nullptr, &mx);
  cv::Mat u8;
  a.convertTo(u8, CV_8U, 255.0 / std::max(mx, 1e-9));
  cv::Mat up;
  cv::resize(u8, up, cv::Size(), scale, scale, cv::INTER_LINEAR);
  return up;
}

std::vector<cv::Rect> detect(const cv::Mat& grey, const std::string& cascade) {
  cv::CascadeClassifier cc(kCascadeDir + cascade);
  std::vector<cv::Rect> d;
  cc.detectMultiScale(grey, d, 1.1, 3);
  return d;
}

int detections_near(const std::vector<cv::Rect>& d, double u, double v, double radius_px) {
  int n = 0;
  for (const cv::Rect& r : d)
    if (std::hypot(r.x + 0.5 * r.width - u, r.y + 0.5 * r.height - v) < radius_px) ++n;
  return n;
}

constexpr double kUpsample = 3.0;

// Works from 0.8 to 3.5 m (measured once, see docs/eval/sim-render.md); the test covers
// 1-3 m, beyond the 1.5-2.5 m.
TEST(RenderTof, HaarFindsFaceInUpsampledAmplitudeAt1To3m) {
  for (const char* file : {"astronaut.png", "grace_hopper.jpg"}) {
    const Texture tex = face_texture(file, "haarcascade_frontalface_default.xml");
    ASSERT_GT(tex.width, 0);
    for (double d : {1.0, 1.5, 2.0, 2.5, 3.0}) {
      const Scene s = head_scene(d, kPi, &tex);
      hal::TofFrame f;
      render_tof(s, kCam, TofProfile{}, 4, f);
      const cv::Mat img = amplitude_u8(f, kUpsample);
      const auto found = detect(img, "haarcascade_frontalface_default.xml");
      const double face_px = kUpsample * f.intrinsics.fx * 0.16 / (d - 0.1);
      EXPECT_GE(detections_near(found, kUpsample * (f.intrinsics.cx + 0.5) - 0.5,
                                kUpsample * (f.intrinsics.cy + 0.5) - 0.5, 0.5 * face_px),
                1)
          << file << " at " << d << " m, face ~" << face_px / kUpsample << " px before upsampling, "
          << found.size() << " detections";
    }
  }
}

// No detection on the back of the head. (The frontal cascade can fire on the smooth,
// bright top of the torso ellipsoid below it, e.g. at 2 m: that is not a face on the
// head and is counted separately; the pipeline's head-size and track checks must reject
// such hits.)
TEST(RenderTof, HaarFindsNoFaceOnBackOfHeadInAmplitude) {
  const Texture tex = face_texture("astronaut.png", "haarcascade_frontalface_default.xml");
  for (double d : {1.5, 2.0, 2.5}) {
    const Scene s = head_scene(d, 0.0, &tex);  // facing away
    hal::TofFrame f;
    render_tof(s, kCam, TofProfile{}, 4, f);
    const cv::Mat img = amplitude_u8(f, kUpsample);
    // head centre projects to the image centre; its outline is ~0.1 m around it
    const double u = kUpsample * (f.intrinsics.cx + 0.5) - 0.5, v = kUpsample * (f.intrinsics.cy + 0.5) - 0.5;
    const double head_px = kUpsample * f.intrinsics.fx * 0.12 / d;
    for (const char* cascade : {"haarcascade_frontalface_default.xml", "haarcascade_profileface.xml"}) {
      cv::Mat flipped;
      cv::flip(img, flipped, 1);
      EXPECT_EQ(detections_near(detect(img, cascade), u, v, head_px), 0) << cascade << " at " << d;
      EXPECT_EQ(detections_near(detect(flipped, cascade), img.cols - 1 - u, v, head_px), 0) << cascade << " at " << d;
    }
  }
}

}  // namespace
}  // namespace att::sim
