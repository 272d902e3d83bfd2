#include "core/verify/verifier.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "hal/geometry.hpp"

using namespace att;
using att::core::people::Track;
using att::core::people::Tracks;
using att::core::verify::Verification;
using att::core::verify::Verifier;
using att::core::verify::VerifierParams;

namespace {
const std::string kData = std::string(ATT_DATA_DIR) + "/tracking/";

hal::Intrinsics intrinsics() {
  hal::Intrinsics K;
  K.width = 640;
  K.height = 480;
  K.fx = K.fy = 320.0 / std::tan(30.0 * M_PI / 180.0);  // 60 deg horizontal FoV
  K.cx = 319.5;
  K.cy = 239.5;
  return K;
}

Eigen::Isometry3d camera_pose() { return hal::RobotGeometry{}.base_to_colour_optical({0, 0, 0}); }

Track track(std::uint32_t id, double x, double y) {
  Track t;
  t.id = id;
  t.position_base_m = {x, y};
  return t;
}

Eigen::Vector2d project(const Eigen::Vector3d& p_base) {
  const auto K = intrinsics();
  const Eigen::Vector3d p = camera_pose().inverse() * p_base;
  return {K.fx * p.x() / p.z() + K.cx, K.fy * p.y() / p.z() + K.cy};
}

// Composites a photo into a grey 640x480 frame so that the photo's face box (found
// with the given cascade on the photo itself) has width face_px and its centre lands
// on pixel `at`. mirror: flip the photo first.
hal::ColourImage composite(const std::string& photo, const std::string& cascade, bool mirror, double face_px,
                           const Eigen::Vector2d& at) {
  cv::Mat img = cv::imread(kData + photo, cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << photo;
  if (mirror) cv::flip(img, img, 1);
  cv::Mat g;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  cv::equalizeHist(g, g);
  cv::CascadeClassifier cc("/usr/share/opencv4/haarcascades/" + cascade);
  std::vector<cv::Rect> r;
  cc.detectMultiScale(g, r, 1.1, 3, 0, cv::Size(20, 20));
  bool flipped = false;
  if (r.empty()) {  // the profile cascade sees faces turned one way only
    cv::Mat gf;
    cv::flip(g, gf, 1);
    cc.detectMultiScale(gf, r, 1.1, 3, 0, cv::Size(20, 20));
    flipped = true;
  }
  EXPECT_FALSE(r.empty()) << photo;
  cv::Rect box = r.empty() ? cv::Rect(0, 0, 100, 100) : r[0];
  if (flipped) box.x = img.cols - box.x - box.width;
  const double s = face_px / box.width;
  cv::Mat scaled;
  cv::resize(img, scaled, cv::Size(), s, s, cv::INTER_AREA);
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(110, 120, 125));
  const int ox = static_cast<int>(std::lround(at.x() - s * (box.x + 0.5 * box.width)));
  const int oy = static_cast<int>(std::lround(at.y() - s * (box.y + 0.5 * box.height)));
  const cv::Rect dst = cv::Rect(ox, oy, scaled.cols, scaled.rows) & cv::Rect(0, 0, 640, 480);
  scaled(cv::Rect(dst.x - ox, dst.y - oy, dst.width, dst.height)).copyTo(frame(dst));
  hal::ColourImage out;
  out.intrinsics = intrinsics();
  out.bgr.assign(frame.data, frame.data + frame.total() * 3);
  return out;
}

double head_px(double depth) { return intrinsics().fx * 0.16 / depth; }

int count(const std::vector<Verification>& v, std::uint32_t id, Verification::Cue cue) {
  int n = 0;
  for (const auto& x : v) n += (x.track_id == id && x.cue == cue);
  return n;
}
}  // namespace

TEST(Verifier, BadCascadePathNamesTheFile) {
  VerifierParams p;
  p.frontal_cascade = "/nonexistent/face.xml";
  try {
    Verifier v(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/face.xml"), std::string::npos);
  }
}

TEST(Verifier, ProjectPatchIsOneMetreTallAroundTrack) {
  const auto K = intrinsics();
  const auto r = core::verify::project_patch({3.0, 0.0}, camera_pose(), K, 1.0, 0.9, 1.0);
  ASSERT_TRUE(r);
  const double depth = 3.0 - camera_pose().translation().x();
  EXPECT_NEAR(r->width, K.fx * 1.0 / depth, 3);
  EXPECT_NEAR(r->height, K.fy * 1.0 / depth, 3);
  EXPECT_NEAR(r->x + 0.5 * r->width, K.cx, 2);
  EXPECT_FALSE(core::verify::project_patch({-3.0, 0.0}, camera_pose(), K, 1.0, 0.9, 1.0));  // behind
}

class VerifierFaces : public ::testing::TestWithParam<std::string> {};

TEST_P(VerifierFaces, FrontalFaceVerifiesTheRightTrackAndGivesFaceHeight) {
  for (const std::string search : {"patches", "frame"}) {
    VerifierParams p;
    p.face_search = search;
    p.upper_body_detector = "none";
    Verifier v(p);
    const Eigen::Vector3d face(2.0, 0.3, 1.55);
    const double depth = 2.0 - camera_pose().translation().x();
    const auto img = composite(GetParam(), "haarcascade_frontalface_default.xml", false, head_px(depth), project(face));
    const Tracks tracks{track(7, 2.0, 0.32), track(8, 2.2, -0.8), track(9, 4.0, 1.5)};
    const auto out = v.process(img, camera_pose(), tracks);
    ASSERT_EQ(count(out, 7, Verification::Cue::kFrontalFace), 1) << search;
    EXPECT_EQ(count(out, 8, Verification::Cue::kFrontalFace), 0);
    EXPECT_EQ(count(out, 9, Verification::Cue::kFrontalFace), 0);
    for (const auto& x : out) {
      if (x.track_id != 7) continue;
      EXPECT_NEAR(x.face_height_m, 1.55, 0.06);
      EXPECT_GT(x.scale_ratio, p.face_ratio_min);
      EXPECT_LT(x.scale_ratio, p.face_ratio_max);
    }
  }
}

TEST_P(VerifierFaces, RejectedWhenTrackFarBehindTheFace) {
  // The face is sized for 2 m, the only track sits on the same line of sight at 5 m.
  const Eigen::Vector3d face(2.0, 0.3, 1.55);
  const double depth = 2.0 - camera_pose().translation().x();
  const auto img = composite(GetParam(), "haarcascade_frontalface_default.xml", false, head_px(depth), project(face));
  const Eigen::Vector2d c = camera_pose().translation().head<2>();
  const Eigen::Vector2d far = c + (Eigen::Vector2d(2.0, 0.3) - c) * (5.0 - c.x()) / (2.0 - c.x());
  const Tracks tracks{track(3, far.x(), far.y())};
  for (const std::string search : {"patches", "frame"}) {
    VerifierParams p;
    p.face_search = search;
    p.upper_body_detector = "none";
    Verifier v(p);
    EXPECT_TRUE(v.process(img, camera_pose(), tracks).empty()) << search;
    if (search == "frame") {
      EXPECT_GE(v.last_stats().faces, 1);
      EXPECT_GE(v.last_stats().faces_rejected_scale, 1);  // check 2 did it
    }
  }
  // and the same image with a track at the right range is accepted (the check is not vacuous)
  VerifierParams p;
  p.face_search = "frame";
  p.upper_body_detector = "none";
  Verifier v(p);
  EXPECT_EQ(v.process(img, camera_pose(), {track(4, 2.0, 0.3)}).size(), 1u);
}

TEST_P(VerifierFaces, RejectedWhenTrackProjectsBesideTheFace) {
  VerifierParams p;
  p.face_search = "frame";
  p.upper_body_detector = "none";
  Verifier v(p);
  const double depth = 2.0 - camera_pose().translation().x();
  const auto img = composite(GetParam(), "haarcascade_frontalface_default.xml", false, head_px(depth),
                             project({2.0, 0.3, 1.55}));
  // 0.42 m beside the face: within the line-of-sight radius, but not within 2 face widths
  EXPECT_TRUE(v.process(img, camera_pose(), {track(5, 2.0, 0.72)}).empty());
  EXPECT_GE(v.last_stats().faces_rejected_position, 1);
}

INSTANTIATE_TEST_SUITE_P(RealPhotos, VerifierFaces, ::testing::Values("astronaut.png", "grace_hopper.jpg"));

TEST(Verifier, ProfileFaceBothWays) {
  for (const bool mirror : {false, true}) {
    VerifierParams p;
    p.upper_body_detector = "none";
    Verifier v(p);
    const double depth = 1.8 - camera_pose().translation().x();
    const auto img =
        composite("camera.png", "haarcascade_profileface.xml", mirror, head_px(depth), project({1.8, -0.2, 1.5}));
    const auto out = v.process(img, camera_pose(), {track(11, 1.8, -0.2), track(12, 1.8, 0.6)});
    EXPECT_EQ(count(out, 11, Verification::Cue::kProfileFace), 1) << "mirror " << mirror;
    EXPECT_EQ(count(out, 12, Verification::Cue::kProfileFace), 0);
  }
}

TEST(Verifier, NothingInAnEmptyScene) {
  Verifier v;
  hal::ColourImage img;
  img.intrinsics = intrinsics();
  img.bgr.assign(640 * 480 * 3, 120);
  EXPECT_TRUE(v.process(img, camera_pose(), {track(1, 2, 0), track(2, 3, 1)}).empty());
  EXPECT_EQ(v.last_stats().regions, 2);
}
