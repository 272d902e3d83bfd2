// Colour renderer against geometry and against OpenCV's Haar cascades.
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

Box wall_at(double x, Bgr c) {
  Box b;
  b.pose = Eigen::Isometry3d(Eigen::Translation3d(x + 0.05, 0, 1.5));
  b.half_extents_m = Eigen::Vector3d(0.05, 20, 20);
  b.material.colour = c;
  b.material.reflectivity = 0.5f;
  return b;
}

Texture to_texture(const cv::Mat& bgr) {
  Texture t;
  t.width = bgr.cols;
  t.height = bgr.rows;
  t.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
  return t;
}

// Face crop from a photo, located with the cascade itself, with the aspect of the
// ellipsoid's face_width_m x face_height_m, about 1.1 face boxes wide, <= 256 px.
Texture face_texture(const std::string& file, const std::string& cascade, bool mirror) {
  cv::Mat img = cv::imread(std::string(ATT_SOURCE_ROOT) + "/tests/data/faces/" + file, cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << file;
  if (mirror) cv::flip(img, img, 1);
  cv::CascadeClassifier cc(kCascadeDir + cascade);
  EXPECT_FALSE(cc.empty());
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Rect> faces;
  cc.detectMultiScale(grey, faces, 1.1, 3);
  EXPECT_FALSE(faces.empty()) << file;
  if (faces.empty()) return {};
  cv::Rect f = *std::max_element(faces.begin(), faces.end(), [](auto& a, auto& b) { return a.area() < b.area(); });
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

// A person's head (facing yaw) with a torso below, in front of a wall.
Scene head_scene(double distance, double yaw, const Texture* face) {
  Scene s;
  s.boxes.push_back(wall_at(distance + 1.5, {170, 175, 180}));
  Ellipsoid head;
  head.pose = Eigen::Translation3d(distance, 0, 1.6) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  head.radii_m = Eigen::Vector3d(0.1, 0.08, 0.115);
  head.material.colour = {30, 40, 50};
  head.face_texture = face;
  s.ellipsoids.push_back(head);
  Ellipsoid torso;
  torso.pose = Eigen::Translation3d(distance, 0, 1.15) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  torso.radii_m = Eigen::Vector3d(0.13, 0.2, 0.32);
  torso.material.colour = {60, 60, 160};
  s.ellipsoids.push_back(torso);
  return s;
}

cv::Mat as_mat(hal::ColourImage& img) {
  return cv::Mat(img.intrinsics.height, img.intrinsics.width, CV_8UC3, img.bgr.data());
}

// Detections whose centre lies within `radius_px` of (u, v).
int detections_near(const std::vector<cv::Rect>& d, double u, double v, double radius_px) {
  int n = 0;
  for (const cv::Rect& r : d) {
    const double cu = r.x + 0.5 * r.width, cv_ = r.y + 0.5 * r.height;
    if (std::hypot(cu - u, cv_ - v) < radius_px) ++n;
  }
  return n;
}

TEST(RenderColour, IntrinsicsFromFov) {
  Scene s;
  s.boxes.push_back(wall_at(3.0, {100, 100, 100}));
  ColourProfile p;
  hal::ColourImage img;
  render_colour(s, camera_at({0, 0, 1.5}), p, 1, img);
  EXPECT_EQ(img.intrinsics.width, 640);
  EXPECT_EQ(img.intrinsics.height, 480);
  EXPECT_NEAR(img.intrinsics.fx, 320.0 / std::tan(30.0 * kPi / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(img.intrinsics.fy, img.intrinsics.fx);
  EXPECT_DOUBLE_EQ(img.intrinsics.cx, 319.5);
  EXPECT_EQ(img.bgr.size(), 640u * 480u * 3u);
}

TEST(RenderColour, BoxColourWhereItProjects) {
  Scene s;
  s.has_floor = false;
  s.light.direction = Eigen::Vector3d(1, 0, 0);  // light travels along +x: faces at -x fully lit
  s.light.ambient = 0.4;
  s.light.diffuse = 0.6;
  s.boxes.push_back(wall_at(4.0, {200, 200, 200}));
  Box box;  // 0.4 m cube, front face at x = 1.8, centred 0.3 m to the left (world +y)
  box.pose = Eigen::Isometry3d(Eigen::Translation3d(2.0, 0.3, 1.5));
  box.half_extents_m = Eigen::Vector3d(0.2, 0.2, 0.2);
  box.material.colour = {20, 40, 220};
  s.boxes.push_back(box);
  ColourProfile p;
  hal::ColourImage img;
  render_colour(s, camera_at({0, 0, 1.5}), p, 7, img);
  const double f = img.intrinsics.fx, cx = img.intrinsics.cx, cy = img.intrinsics.cy;
  // front face x = 1.8: y in [0.1, 0.5] -> u = cx - f*y/1.8; z in [1.3, 1.7] -> v = cy -+ f*0.2/1.8
  const double u_left = cx - f * 0.5 / 1.8, u_right = cx - f * 0.1 / 1.8;
  const double v_top = cy - f * 0.2 / 1.8, v_bot = cy + f * 0.2 / 1.8;
  // The -y side face (y = 0.1, x 1.8..2.2) is visible to the right of the front face,
  // lit by ambient light only (normal perpendicular to the light).
  const double u_side_right = cx - f * 0.1 / 2.2;
  const cv::Mat m = as_mat(img);
  int inside = 0, inside_ok = 0, outside = 0, outside_ok = 0, side = 0, side_ok = 0;
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) {
      const cv::Vec3b px = m.at<cv::Vec3b>(v, u);
      const bool in = u > u_left + 1 && u < u_right - 1 && v > v_top + 1 && v < v_bot - 1;
      const bool out = u < u_left - 2 || u > u_side_right + 2 || v < v_top - 2 || v > v_bot + 2;
      const bool on_side = u > u_right + 2 && u < u_side_right - 2 && std::abs(v - cy) < 20;
      if (in) {
        ++inside;
        // fully lit: colour * (0.4 + 0.6) = colour, +- noise
        inside_ok += std::abs(px[0] - 20) <= 12 && std::abs(px[1] - 40) <= 12 && std::abs(px[2] - 220) <= 12;
      } else if (on_side) {
        ++side;
        side_ok += std::abs(px[0] - 8) <= 12 && std::abs(px[1] - 16) <= 12 && std::abs(px[2] - 88) <= 12;
      } else if (out) {
        ++outside;
        outside_ok += std::abs(px[0] - 200) <= 12 && std::abs(px[1] - 200) <= 12 && std::abs(px[2] - 200) <= 12;
      }
    }
  EXPECT_GT(inside, 3000);  // ~ (0.4/1.8 * 554)^2 / 4 ... a 123 x 123 px square
  EXPECT_EQ(inside_ok, inside);
  EXPECT_EQ(outside_ok, outside);
  EXPECT_GT(side, 50);  // ~5.6 px wide strip, 40 rows, minus margins
  EXPECT_EQ(side_ok, side);  // 0.4 * (20, 40, 220)
}

TEST(RenderColour, LambertShading) {
  Scene s;
  s.has_floor = false;
  s.boxes.push_back(wall_at(3.0, {200, 100, 50}));
  s.light.ambient = 0.3;
  s.light.diffuse = 0.7;
  ColourProfile p;
  p.noise_sd = 0;
  hal::ColourImage img;
  // wall normal is -x; light travelling at 60 deg from +x: cos = 0.5 -> shade 0.65
  s.light.direction = Eigen::Vector3d(std::cos(kPi / 3), std::sin(kPi / 3), 0);
  render_colour(s, camera_at({0, 0, 1.5}), p, 1, img);
  const cv::Vec3b c = as_mat(img).at<cv::Vec3b>(240, 320);
  EXPECT_NEAR(c[0], 200 * 0.65, 1.0);
  EXPECT_NEAR(c[1], 100 * 0.65, 1.0);
  EXPECT_NEAR(c[2], 50 * 0.65, 1.0);
  // light from behind the wall: ambient only
  s.light.direction = Eigen::Vector3d(-1, 0, 0);
  render_colour(s, camera_at({0, 0, 1.5}), p, 1, img);
  EXPECT_NEAR(as_mat(img).at<cv::Vec3b>(240, 320)[0], 200 * 0.3, 1.0);
}

TEST(RenderColour, NoiseLevelAndDeterminism) {
  Scene s;
  s.has_floor = false;
  s.boxes.push_back(wall_at(3.0, {120, 120, 120}));
  s.light.direction = Eigen::Vector3d(1, 0, 0);
  ColourProfile p;  // noise_sd = 2
  hal::ColourImage a, b, c;
  render_colour(s, camera_at({0, 0, 1.5}), p, 42, a);
  render_colour(s, camera_at({0, 0, 1.5}), p, 42, b);
  render_colour(s, camera_at({0, 0, 1.5}), p, 43, c);
  EXPECT_EQ(a.bgr, b.bgr);
  EXPECT_NE(a.bgr, c.bgr);
  double sum = 0, sum2 = 0;
  for (std::uint8_t v : a.bgr) {
    sum += v;
    sum2 += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(a.bgr.size());
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 120.0, 0.2);
  EXPECT_NEAR(sd, 2.0, 0.3);
}

TEST(RenderColour, TexturedBoxFaceNotMirrored) {
  // Left half of the texture red, right half blue: seen from the front, red on the left.
  Texture t;
  t.width = 64;
  t.height = 64;
  t.bgr.resize(64 * 64 * 3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      std::uint8_t* px = &t.bgr[(y * 64 + x) * 3];
      px[0] = x < 32 ? 0 : 255;
      px[1] = 0;
      px[2] = x < 32 ? 255 : 0;
    }
  Scene s;
  s.has_floor = false;
  s.light.direction = Eigen::Vector3d(1, 0, 0);
  Box box;
  box.pose = Eigen::Isometry3d(Eigen::Translation3d(2.0, 0, 1.5));
  box.half_extents_m = Eigen::Vector3d(0.2, 0.2, 0.2);
  box.material.texture = &t;
  s.boxes.push_back(box);
  hal::ColourImage img;
  render_colour(s, camera_at({0, 0, 1.5}), ColourProfile{}, 1, img);
  const cv::Mat m = as_mat(img);
  const cv::Vec3b left = m.at<cv::Vec3b>(240, 300), right = m.at<cv::Vec3b>(240, 340);
  EXPECT_GT(left[2], 200);
  EXPECT_LT(left[0], 50);
  EXPECT_GT(right[0], 200);
  EXPECT_LT(right[2], 50);
}

struct FaceCase {
  const char* file;
  const char* cascade;
  bool mirror_photo;
};

// Run the cascade (scale 1.1, 3 neighbours) on the rendered image, also mirrored for the
// profile cascade (it finds faces turned one way only).
std::vector<cv::Rect> detect(const cv::Mat& bgr, const std::string& cascade) {
  cv::CascadeClassifier cc(kCascadeDir + cascade);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Rect> d;
  cc.detectMultiScale(grey, d, 1.1, 3);
  if (cascade.find("profile") != std::string::npos) {
    cv::Mat flipped;
    cv::flip(grey, flipped, 1);
    std::vector<cv::Rect> d2;
    cc.detectMultiScale(flipped, d2, 1.1, 3);
    for (cv::Rect r : d2) {
      r.x = grey.cols - r.x - r.width;
      d.push_back(r);
    }
  }
  return d;
}

void expect_face_found(const FaceCase& fc, std::initializer_list<double> distances) {
  const Texture tex = face_texture(fc.file, fc.cascade, fc.mirror_photo);
  ASSERT_GT(tex.width, 0);
  for (double d : distances) {
    const Scene s = head_scene(d, kPi, &tex);
    hal::ColourImage img;
    render_colour(s, camera_at({0, 0, 1.6}), ColourProfile{}, 3, img);
    const cv::Mat m = as_mat(img);
    const auto found = detect(m, fc.cascade);
    const double face_px = img.intrinsics.fx * 0.16 / (d - 0.1);
    EXPECT_GE(detections_near(found, img.intrinsics.cx, img.intrinsics.cy, 0.5 * face_px), 1)
        << fc.file << " at " << d << " m (face ~" << face_px << " px), " << found.size() << " detections";
  }
}

TEST(RenderColour, HaarFindsFrontalPhotoFacesAt1To3m) {
  expect_face_found({"astronaut.png", "haarcascade_frontalface_default.xml", false}, {1.0, 1.5, 2.0, 2.5, 3.0});
  expect_face_found({"grace_hopper.jpg", "haarcascade_frontalface_default.xml", false}, {1.0, 1.5, 2.0, 2.5, 3.0});
}

// The profile photo mapped onto the head front: found at 1-2.5 m; at 3 m (face ~28 px)
// the profile cascade misses it (see docs/eval/sim-render.md).
TEST(RenderColour, HaarFindsProfilePhotoFaceAt1To2_5m) {
  expect_face_found({"camera.png", "haarcascade_profileface.xml", false}, {1.0, 1.5, 2.0, 2.5});
}

TEST(RenderColour, HaarFindsNoFaceOnBackOfHead) {
  const Texture tex = face_texture("astronaut.png", "haarcascade_frontalface_default.xml", false);
  for (double d : {1.0, 2.0, 3.0}) {
    const Scene s = head_scene(d, 0.0, &tex);  // facing away from the camera
    hal::ColourImage img;
    render_colour(s, camera_at({0, 0, 1.6}), ColourProfile{}, 3, img);
    const cv::Mat m = as_mat(img);
    EXPECT_TRUE(detect(m, "haarcascade_frontalface_default.xml").empty()) << d;
    EXPECT_TRUE(detect(m, "haarcascade_profileface.xml").empty()) << d;
  }
}

}  // namespace
}  // namespace att::sim
