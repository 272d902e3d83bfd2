// The simulated faces are real photographs: OpenCV's Haar cascades (Debian's
// opencv-data) must find them in colour and ToF amplitude images at the distances the
// scenarios use, and must not find a face on the back of a head.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "drivers/sim/world.hpp"

namespace att::sim {
namespace {

const char* kFrontal = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";

/// One person at distance d in front of the robot, facing it (or facing away), plus a wall.
std::unique_ptr<World> world_with_person(double d, double yaw, const std::string& face, const TofProfile& tof = {}) {
  const auto dir = std::filesystem::temp_directory_path() / "att_sim_faces_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / ("f_" + face + ".yaml");
  std::ofstream(p) << "name: f\nroom:\n  walls:\n    - {from_m: [5, -3], to_m: [5, 3]}\npeople:\n"
                      "  - {height_m: 1.72, face: '" << face << "', start_m: [" << d << ", 0], start_yaw_rad: "
                   << yaw << "}\n";
  SensorProfiles sp;
  sp.tof = tof;
  return std::make_unique<World>(load_scenario(p.string()), hal::RobotGeometry{}, sp);
}

/// Head joints that aim the cameras at the person's head.
std::array<double, 3> look_at_head(const World& w, hal::Time t) {
  const Eigen::Vector3d h = w.base_pose(t).inverse() * w.ground_truth(t).persons.at(0).head_m;
  const Eigen::Vector3d neck = w.geometry().base_to_head({0, 0, 0}).translation();
  return {0.0, std::atan2(h.y() - neck.y(), h.x() - neck.x()),
          -std::atan2(h.z() - neck.z(), (h - neck).head<2>().norm())};
}

struct View {
  cv::Mat grey;
  cv::Point2d head_px;  ///< projected head centre (before upsampling)
  double head_radius_px = 0;
};

/// Number of detections centred on the head (false positives elsewhere, e.g. on the
/// neck, are a detector matter and do not count as "a face on the back of the head").
int faces_in(const View& view, double upsample) {
  const cv::Mat& grey = view.grey;
  static cv::CascadeClassifier cascade(kFrontal);
  cv::Mat g = grey;
  if (upsample != 1.0) cv::resize(grey, g, cv::Size(), upsample, upsample, cv::INTER_LINEAR);
  std::vector<cv::Rect> found;
  cascade.detectMultiScale(g, found, 1.1, 3, 0, cv::Size(20, 20));
  if (const char* dump = std::getenv("ATT_SIM_DUMP")) {  // debugging aid: save what the cascade saw
    static int n = 0;
    cv::Mat vis;
    cv::cvtColor(g, vis, cv::COLOR_GRAY2BGR);
    for (const auto& r : found) cv::rectangle(vis, r, cv::Scalar(0, 0, 255), 1);
    cv::imwrite(std::string(dump) + "/face_" + std::to_string(n++) + ".png", vis);
  }
  int on_head = 0;
  for (const auto& r : found) {
    const cv::Point2d c((r.x + 0.5 * r.width) / upsample, (r.y + 0.5 * r.height) / upsample);
    if (cv::norm(c - view.head_px) < 1.2 * view.head_radius_px) ++on_head;
  }
  return on_head;
}

void project_head(const World& w, hal::Time t, const Eigen::Isometry3d& world_T_optical, const hal::Intrinsics& k,
                  View& v) {
  const Eigen::Vector3d h = world_T_optical.inverse() * w.ground_truth(t).persons.at(0).head_m;
  v.head_px = cv::Point2d(k.fx * h.x() / h.z() + k.cx, k.fy * h.y() / h.z() + k.cy);
  v.head_radius_px = k.fx * 0.1 / h.z();
}

View colour_view(const World& w, double s) {
  const hal::Time t = w.stamp_at(s);
  hal::ColourImage img;
  const auto q = look_at_head(w, t);
  w.render_colour(t, q, 1, img);
  cv::Mat bgr(img.intrinsics.height, img.intrinsics.width, CV_8UC3, img.bgr.data());
  View v;
  cv::cvtColor(bgr, v.grey, cv::COLOR_BGR2GRAY);
  project_head(w, t, w.base_pose(t) * w.geometry().base_to_colour_optical(q), img.intrinsics, v);
  return v;
}

View amplitude_view(const World& w, double s) {
  const hal::Time t = w.stamp_at(s);
  hal::TofFrame f;
  const auto q = look_at_head(w, t);
  w.render_tof(t, q, 1, f);
  cv::Mat a(f.intrinsics.height, f.intrinsics.width, CV_32FC1, f.amplitude.data());
  double mx = 0;
  cv::minMaxLoc(a, nullptr, &mx);
  View v;
  a.convertTo(v.grey, CV_8UC1, mx > 0 ? 255.0 / mx : 1.0);
  project_head(w, t, w.base_pose(t) * w.geometry().base_to_tof_optical(q), f.intrinsics, v);
  return v;
}

class SimFaces : public ::testing::TestWithParam<std::tuple<std::string, double>> {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kFrontal)) GTEST_SKIP() << "opencv-data not installed";
  }
};

TEST_P(SimFaces, ColourFrontalFaceIsFoundBackOfHeadIsNot) {
  const auto& [face, d] = GetParam();
  const auto front = world_with_person(d, 3.14159265, face);
  EXPECT_GE(faces_in(colour_view(*front, 1.0), 1.0), 1) << face << " at " << d << " m";
  const auto back = world_with_person(d, 0.0, face);
  EXPECT_EQ(faces_in(colour_view(*back, 1.0), 1.0), 0) << face << " back at " << d << " m";
}

INSTANTIATE_TEST_SUITE_P(Distances, SimFaces,
                         ::testing::Combine(::testing::Values("astronaut", "grace_hopper"),
                                            ::testing::Values(1.0, 2.0, 3.0)));

TEST(SimFacesProfile, SideViewShowsAProfileFace) {
  const char* kProfile = "/usr/share/opencv4/haarcascades/haarcascade_profileface.xml";
  if (!std::filesystem::exists(kProfile)) GTEST_SKIP() << "opencv-data not installed";
  cv::CascadeClassifier cascade(kProfile);
  // The profile cascade finds faces looking one way; run it on the image and its mirror.
  for (double yaw : {1.5708, -1.5708}) {
    const auto w = world_with_person(1.5, yaw, "astronaut");
    const View v = colour_view(*w, 1.0);
    int hits = 0;
    for (bool mirror : {false, true}) {
      cv::Mat g = v.grey;
      if (mirror) cv::flip(v.grey, g, 1);
      std::vector<cv::Rect> found;
      cascade.detectMultiScale(g, found, 1.1, 3, 0, cv::Size(20, 20));
      for (const auto& r : found) {
        cv::Point2d c(r.x + 0.5 * r.width, r.y + 0.5 * r.height);
        if (mirror) c.x = g.cols - 1 - c.x;
        if (cv::norm(c - v.head_px) < 1.2 * v.head_radius_px) ++hits;
      }
    }
    EXPECT_GE(hits, 1) << "profile at yaw " << yaw;
  }
}

TEST(SimFacesTof, AmplitudeFaceIsFoundWhenUpsampled) {
  if (!std::filesystem::exists(kFrontal)) GTEST_SKIP() << "opencv-data not installed";
  for (double d : {1.2, 2.0}) {
    const auto w = world_with_person(d, 3.14159265, "astronaut");
    EXPECT_GE(faces_in(amplitude_view(*w, 1.0), 3.0), 1) << "SR4000 amplitude, x3, at " << d << " m";
    const auto back = world_with_person(d, 0.0, "astronaut");
    EXPECT_EQ(faces_in(amplitude_view(*back, 1.0), 3.0), 0) << "back of the head at " << d << " m";
  }
  const auto modern = world_with_person(2.0, 3.14159265, "grace_hopper", tof_profile_modern());
  EXPECT_GE(faces_in(amplitude_view(*modern, 1.0), 2.0), 1) << "modern ToF amplitude at 2 m";
}

}  // namespace
}  // namespace att::sim
