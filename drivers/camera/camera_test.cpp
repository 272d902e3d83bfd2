#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/pcd_frame.hpp"
#include "drivers/camera/replay_camera.hpp"
#include "drivers/camera/v4l2_colour.hpp"
#include "hal/geometry.hpp"

using namespace att::drivers::camera;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

static fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("att_camera_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(PcdFrame, RealKinectCloudBecomesADepthFrameWithFittedIntrinsics) {
  att::hal::TofFrame f;
  load_pcd_as_tof(std::string(ATT_DATA_DIR) + "/depth/five_people.pcd", f);
  EXPECT_EQ(f.intrinsics.width, 640);
  EXPECT_EQ(f.intrinsics.height, 480);
  // a Kinect: fx ~ 525 px, principal point near the centre
  EXPECT_NEAR(f.intrinsics.fx, 525, 30);
  EXPECT_NEAR(f.intrinsics.fy, 525, 30);
  EXPECT_NEAR(f.intrinsics.cx, 319.5, 15);
  EXPECT_NEAR(f.intrinsics.cy, 239.5, 15);
  float lo = 1e9f, hi = 0;
  std::size_t valid = 0;
  for (float d : f.depth_m) {
    if (d <= 0) continue;
    ++valid;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_GT(valid, 100000u);
  EXPECT_NEAR(lo, 1.8, 0.3);  // the README: depth 1.8-9.8 m
  EXPECT_NEAR(hi, 9.8, 0.5);
  // the amplitude (from RGB) is there where the depth is
  double sum = 0;
  for (std::size_t i = 0; i < f.depth_m.size(); ++i)
    if (f.depth_m[i] > 0) sum += f.amplitude[i];
  EXPECT_GT(sum / static_cast<double>(valid), 10.0);
}

TEST(PcdFrame, MissingOrBrokenFilesNameTheFile) {
  att::hal::TofFrame f;
  const fs::path d = temp_dir("broken");
  std::ofstream(d / "x.pcd") << "not a pcd";
  try {
    load_pcd_as_tof((d / "x.pcd").string(), f);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.pcd"), std::string::npos);
  }
  EXPECT_THROW(load_pcd_as_tof((d / "missing.pcd").string(), f), std::runtime_error);
  // a real file cut short (a recording interrupted mid-write)
  {
    std::ifstream src(std::string(ATT_DATA_DIR) + "/depth/five_people.pcd", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
    std::ofstream(d / "cut.pcd", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  try {
    load_pcd_as_tof((d / "cut.pcd").string(), f);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST(ReplayTof, PlaysARealCloudFolderThenEnds) {
  const fs::path d = temp_dir("tof");
  fs::copy_file(std::string(ATT_DATA_DIR) + "/depth/five_people.pcd", d / "0001.pcd");
  fs::copy_file(std::string(ATT_DATA_DIR) + "/depth/five_people.pcd", d / "0002.pcd");
  ReplayParams p;
  p.folder = d.string();
  p.realtime = false;
  ReplayTofCamera cam(p);
  cam.configure();
  cam.start();
  att::hal::TofFrame f;
  EXPECT_EQ(cam.read(f, 1s), att::hal::ReadStatus::kOk);
  EXPECT_EQ(cam.read(f, 1s), att::hal::ReadStatus::kOk);
  EXPECT_EQ(f.header.seq, 1u);
  EXPECT_EQ(cam.read(f, 1s), att::hal::ReadStatus::kEnd);
}

TEST(ReplayColour, PacesByStampsAndLoops) {
  const fs::path d = temp_dir("colour");
  for (int i = 0; i < 3; ++i) {
    cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10 * i, 20, 30));
    cv::imwrite((d / ("frame_" + std::to_string(i) + ".png")).string(), img);
  }
  std::ofstream(d / "stamps.csv") << "file,stamp_s\nframe_0.png,10.0\nframe_1.png,10.1\nframe_2.png,10.2\n";
  ReplayParams p;
  p.folder = d.string();
  p.loop = true;
  ReplayColourCamera cam(p);
  cam.configure();
  cam.start();
  att::hal::ColourImage img;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 3; ++i) ASSERT_EQ(cam.read(img, 1s), att::hal::ReadStatus::kOk);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 190ms);  // frames 0.1 s apart were waited for
  EXPECT_EQ(img.bgr[0], 20);  // third frame: blue = 10 * 2
  EXPECT_EQ(img.intrinsics.width, 64);
  EXPECT_EQ(cam.read(img, 1s), att::hal::ReadStatus::kOk);  // loops
  EXPECT_EQ(img.bgr[0], 0);
}

TEST(ReplayColour, EmptyFolderIsAClearError) {
  ReplayParams p;
  p.folder = temp_dir("empty").string();
  ReplayColourCamera cam(p);
  EXPECT_THROW(cam.configure(), std::runtime_error);
  p.folder = "/nonexistent/folder";
  ReplayColourCamera cam2(p);
  EXPECT_THROW(cam2.configure(), std::runtime_error);
}

TEST(V4l2Colour, AMissingDeviceFailsClearlyAndRetriesWithBackoff) {
  V4l2Params p;
  p.device = "/dev/video-attentiond-test-missing";
  V4l2ColourCamera cam(p);
  try {
    cam.configure();
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.device), std::string::npos) << e.what();
  }
  EXPECT_EQ(cam.health().state, att::hal::HealthState::kFailed);
  att::hal::ColourImage img;
  EXPECT_EQ(cam.read(img, 50ms), att::hal::ReadStatus::kError);
  EXPECT_EQ(cam.read(img, 50ms), att::hal::ReadStatus::kTimeout);  // backing off, not hammering
  EXPECT_GE(cam.counters().reconnects, 1u);
  EXPECT_NE(cam.health().reason.find("retrying"), std::string::npos);
}

TEST(V4l2Colour, IntrinsicsFromFieldOfView) {
  const auto k = att::hal::intrinsics_from_fov(640, 480, 60.0);
  EXPECT_NEAR(k.fx, 320.0 / std::tan(M_PI / 6), 1e-9);
  EXPECT_NEAR(k.cx, 319.5, 1e-12);
}
