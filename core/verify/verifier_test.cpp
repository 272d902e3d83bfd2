#include "core/verify/verifier.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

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
  // the photo's face box, found once per (photo, cascade, mirror): the cascade over the
  // whole photo costs more than the verifier's searches
  static std::map<std::string, cv::Rect> boxes;
  const std::string key = photo + "|" + cascade + "|" + (mirror ? "m" : "");
  auto it = boxes.find(key);
  if (it == boxes.end()) {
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
    cv::Rect b = r.empty() ? cv::Rect(0, 0, 100, 100) : r[0];
    if (flipped) b.x = img.cols - b.x - b.width;
    it = boxes.emplace(key, b).first;
  }
  const cv::Rect box = it->second;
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

// The whole-frame search of the check tests uses the Haar frontal cascade, which finds
// both photos at 1:1 (the default LBP cascade needs the band's upsampling for Grace
// Hopper): these tests are about the checks, which do not depend on the cascade.
void haar_for_frame(VerifierParams& p) {
  if (p.face_search != "frame") return;
  p.frontal_cascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
  p.min_neighbors = 3;
}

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
    haar_for_frame(p);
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
    haar_for_frame(p);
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
  haar_for_frame(p);
  Verifier v(p);
  EXPECT_EQ(v.process(img, camera_pose(), {track(4, 2.0, 0.3)}).size(), 1u);
}

TEST_P(VerifierFaces, RejectedWhenTrackProjectsBesideTheFace) {
  VerifierParams p;
  p.face_search = "frame";
  p.upper_body_detector = "none";
  haar_for_frame(p);
  Verifier v(p);
  const double depth = 2.0 - camera_pose().translation().x();
  const auto img = composite(GetParam(), "haarcascade_frontalface_default.xml", false, head_px(depth),
                             project({2.0, 0.3, 1.55}));
  // 0.42 m beside the face: within the line-of-sight radius, but not within 2 face widths
  EXPECT_TRUE(v.process(img, camera_pose(), {track(5, 2.0, 0.72)}).empty());
  EXPECT_GE(v.last_stats().faces_rejected_position, 1);
}

INSTANTIATE_TEST_SUITE_P(RealPhotos, VerifierFaces, ::testing::Values("astronaut.png", "grace_hopper.jpg"));

// The profile cascade runs on the image and on its mirror. With split_passes (default)
// a track's search runs one pass per frame, in the sequence frontal, frontal, profile,
// frontal, frontal, mirrored profile (profile_every 2), so a profile face is verified
// within one cycle of six searches of its track; without, every search runs all three.
TEST(Verifier, ProfileFaceBothWays) {
  for (const bool split : {true, false})
    for (const bool mirror : {false, true}) {
      VerifierParams p;
      p.upper_body_detector = "none";
      p.split_passes = split;
      ASSERT_EQ(p.profile_every, 2);
      Verifier v(p);
      const double depth = 1.8 - camera_pose().translation().x();
      auto img =
          composite("camera.png", "haarcascade_profileface.xml", mirror, head_px(depth), project({1.8, -0.2, 1.5}));
      const Tracks tracks{track(11, 1.8, -0.2), track(12, 1.8, 0.6)};
      int profile11 = 0, profile12 = 0, frame_of_first = -1;
      for (int frame = 0; frame < 24; ++frame) {  // one track per frame: 12 searches of each
        img.header.stamp += std::chrono::milliseconds(33);
        const auto out = v.process(img, camera_pose(), tracks);
        EXPECT_LE(v.last_stats().cascade_passes, split ? 1 : 3);
        const int n = count(out, 11, Verification::Cue::kProfileFace);
        if (n > 0 && frame_of_first < 0) frame_of_first = frame;
        profile11 += n;
        profile12 += count(out, 12, Verification::Cue::kProfileFace);
      }
      EXPECT_GE(profile11, 1) << "mirror " << mirror << " split " << split;  // then skipped for 1 s
      EXPECT_EQ(profile12, 0);
      // track 11 is searched in frames 0, 2, 4, ...: the profile passes are its 3rd, 6th,
      // 9th and 12th searches (frames 4, 10, 16, 22: P and M, then P and M at the other
      // scale phase); the profile cascade may find this photo's face either way round.
      // Without splitting: at its first or second search (scale phases).
      if (split) {
        EXPECT_TRUE(frame_of_first == 4 || frame_of_first == 10 || frame_of_first == 16 || frame_of_first == 22)
            << frame_of_first << " mirror " << mirror;
      } else {
        EXPECT_TRUE(frame_of_first == 0 || frame_of_first == 2) << frame_of_first << " mirror " << mirror;
      }
    }
}

TEST(Verifier, NothingInAnEmptyScene) {
  hal::ColourImage img;
  img.intrinsics = intrinsics();
  img.bgr.assign(640 * 480 * 3, 120);
  const Tracks tracks{track(1, 2, 0), track(2, 3, 1)};
  {
    VerifierParams p;
    p.max_tracks_per_frame = 0;  // all
    Verifier v(p);
    EXPECT_TRUE(v.process(img, camera_pose(), tracks).empty());
    EXPECT_EQ(v.last_stats().regions, 2);
  }
  // default: one track per frame, taking turns
  Verifier v;
  ASSERT_EQ(v.params().max_tracks_per_frame, 1);
  for (int frame = 0; frame < 4; ++frame) {
    img.header.stamp += std::chrono::milliseconds(33);
    EXPECT_TRUE(v.process(img, camera_pose(), tracks).empty());
    EXPECT_EQ(v.last_stats().regions, 1);
    EXPECT_EQ(v.last_stats().deferred, 1);
  }
}

TEST(Verifier, FaceBandIsTheHeadPartOfThePatchAndNarrowsWithAKnownFaceHeight) {
  const auto K = intrinsics();
  VerifierParams p;
  const auto patch = core::verify::project_patch({2.5, 0.2}, camera_pose(), K, p.patch_width_m, p.patch_bottom_m,
                                                 p.patch_height_m);
  const auto band = core::verify::face_band({2.5, 0.2}, 0.0, camera_pose(), K, p);
  const auto known = core::verify::face_band({2.5, 0.2}, 1.6, camera_pose(), K, p);
  ASSERT_TRUE(patch && band && known);
  EXPECT_LT(band->width, patch->width);  // no wider than check 1 can accept
  EXPECT_LT(known->height, 0.75 * band->height);
  EXPECT_LE(band->area(), patch->area());
  // faces at sitting (1.1 m) and standing (1.75 m) heights lie inside the band
  for (double z : {1.1, 1.75}) {
    const Eigen::Vector2d uv = project({2.5, 0.2, z});
    EXPECT_TRUE(band->contains(cv::Point(static_cast<int>(uv.x()), static_cast<int>(uv.y())))) << z;
  }
  // and a face a whole face width beside the track is still inside (check 1 could accept it)
  const Eigen::Vector2d side = project({2.5, 0.2 + 0.16, 1.6});
  EXPECT_TRUE(known->contains(cv::Point(static_cast<int>(side.x()), static_cast<int>(side.y()))));
}

TEST_P(VerifierFaces, PatchSearchRejectsFacesAtScalesImpossibleForTheRange) {
  // A face 2.2x and 0.4x the size a standard head has at the track's range, on the
  // track's line of sight: neither may verify it, in either search mode.
  const Eigen::Vector3d face(2.0, 0.3, 1.55);
  const double depth = 2.0 - camera_pose().translation().x();
  for (const double factor : {2.2, 0.4}) {
    const auto img =
        composite(GetParam(), "haarcascade_frontalface_default.xml", false, factor * head_px(depth), project(face));
    for (const std::string search : {"patches", "frame"}) {
      VerifierParams p;
      p.face_search = search;
      p.upper_body_detector = "none";
      p.max_upsample = 1.0;  // the 0.4x face is ~14 px: no whole-frame upsampling either
      haar_for_frame(p);
      Verifier v(p);
      EXPECT_TRUE(v.process(img, camera_pose(), {track(4, 2.05, 0.3)}).empty()) << search << " x" << factor;
    }
  }
  // the big face is found by the whole-frame search and rejected by check 2 (not vacuous)
  const auto big = composite(GetParam(), "haarcascade_frontalface_default.xml", false, 2.2 * head_px(depth), project(face));
  VerifierParams p;
  p.face_search = "frame";
  p.upper_body_detector = "none";
  haar_for_frame(p);
  Verifier v(p);
  EXPECT_TRUE(v.process(big, camera_pose(), {track(4, 2.05, 0.3)}).empty());
  EXPECT_GE(v.last_stats().faces_rejected_scale, 1);
  // and the right size is verified by the patch search (within two searches: the second
  // one samples the scales half a pyramid step apart, alternate_scale_phase)
  auto right = composite(GetParam(), "haarcascade_frontalface_default.xml", false, head_px(depth), project(face));
  Verifier patches;
  int found = 0;
  for (int frame = 0; frame < 2 && found == 0; ++frame) {
    right.header.stamp += std::chrono::milliseconds(33);
    found = count(patches.process(right, camera_pose(), {track(4, 2.05, 0.3)}), 4, Verification::Cue::kFrontalFace);
  }
  EXPECT_EQ(found, 1);
}

TEST(Verifier, RecentlyVerifiedTrackIsSkippedUntilTheIntervalIsOver) {
  const double depth = 2.0 - camera_pose().translation().x();
  auto img = composite("astronaut.png", "haarcascade_frontalface_default.xml", false, head_px(depth),
                       project({2.0, 0.3, 1.55}));
  const Tracks tracks{track(7, 2.05, 0.3)};
  VerifierParams p;
  p.upper_body_detector = "none";
  ASSERT_DOUBLE_EQ(p.reverify_interval_s, 1.0);
  Verifier v(p);
  const hal::Time t0 = img.header.stamp;
  EXPECT_EQ(v.process(img, camera_pose(), tracks).size(), 1u);
  img.header.stamp = t0 + std::chrono::milliseconds(500);
  EXPECT_TRUE(v.process(img, camera_pose(), tracks).empty());
  EXPECT_EQ(v.last_stats().skipped_recent, 1);
  EXPECT_EQ(v.last_stats().regions, 0);
  EXPECT_EQ(v.last_stats().cascade_passes, 0);
  img.header.stamp = t0 + std::chrono::milliseconds(1100);
  EXPECT_EQ(v.process(img, camera_pose(), tracks).size(), 1u);  // due again
  // a new track with another id is not skipped
  img.header.stamp = t0 + std::chrono::milliseconds(1200);
  EXPECT_EQ(v.process(img, camera_pose(), {track(8, 2.05, 0.3)}).size(), 1u);
  // interval 0: every frame
  p.reverify_interval_s = 0;
  p.split_passes = false;  // every search runs the frontal pass (split: frontal, frontal, profile, ...)
  Verifier every(p);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(every.process(img, camera_pose(), tracks).size(), 1u);
}

TEST(Verifier, VerifiedTrackWaitsWhileUnverifiedOnesAreSearchedButIsNotStarved) {
  const double depth = 2.0 - camera_pose().translation().x();
  auto img = composite("astronaut.png", "haarcascade_frontalface_default.xml", false, head_px(depth),
                       project({2.0, 0.3, 1.55}));
  const Tracks tracks{track(1, 2.05, 0.3), track(2, 2.5, -0.9), track(3, 3.0, 1.2)};  // 2, 3: no face
  VerifierParams p;
  p.upper_body_detector = "none";
  Verifier v(p);
  const hal::Time t0 = img.header.stamp;
  int searches_of_1 = 0, verifications_of_1 = 0;
  for (int frame = 0; frame < 60; ++frame) {  // 2 s at 30 Hz
    img.header.stamp = t0 + std::chrono::milliseconds(33 * frame);
    const auto out = v.process(img, camera_pose(), tracks);
    EXPECT_LE(v.last_stats().regions, 1);
    for (const auto& o : out) {
      EXPECT_EQ(o.track_id, 1u);  // the empty tracks never verify
      ++verifications_of_1;
    }
    searches_of_1 += v.last_stats().skipped_recent == 0 && v.last_stats().deferred < 2;
  }
  // track 1 verified at 0 s and again after each 1 s interval: 2 or 3 times in 2 s,
  // the other 57+ frames went to the unverified tracks
  EXPECT_GE(verifications_of_1, 2);
  EXPECT_LE(verifications_of_1, 3);
}

TEST(Verifier, CostPerFrameIsBoundedByTheTrackCap) {
  // 8 tracks at 1-4 m: the number of regions, cascade passes and searched pixels per
  // frame is bounded by max_tracks_per_frame, not by the number of tracks.
  hal::ColourImage img;
  img.intrinsics = intrinsics();
  cv::Mat frame(480, 640, CV_8UC3);
  cv::randn(frame, cv::Scalar(110, 120, 125), cv::Scalar(25, 25, 25));
  img.bgr.assign(frame.data, frame.data + frame.total() * 3);
  Tracks tracks;
  for (int i = 0; i < 8; ++i) tracks.push_back(track(20 + i, 1.2 + 0.4 * i, (i % 2 ? 0.4 : -0.4) * (1 + 0.2 * i)));
  long unbounded_pixels = 0;
  {
    VerifierParams p;
    p.max_tracks_per_frame = 0;
    p.upper_body_detector = "none";
    Verifier v(p);
    v.process(img, camera_pose(), tracks);
    EXPECT_EQ(v.last_stats().regions, 8);
    unbounded_pixels = v.last_stats().search_pixels;
  }
  VerifierParams p;
  p.max_tracks_per_frame = 2;
  p.upper_body_detector = "none";
  Verifier v(p);
  for (int f = 0; f < 8; ++f) {
    img.header.stamp += std::chrono::milliseconds(33);
    EXPECT_TRUE(v.process(img, camera_pose(), tracks).empty());
    const auto& s = v.last_stats();
    EXPECT_EQ(s.regions, 2);
    EXPECT_EQ(s.deferred, 6);
    EXPECT_LE(s.cascade_passes, 2 * 3);  // frontal + profile + mirrored profile per track
    EXPECT_LT(s.search_pixels, unbounded_pixels / 2);
    // each band is rescaled so the smallest searched face is patch_face_px wide: whatever
    // the range, a pass sees at most the band's size in metres at that resolution
    const double px_per_m = p.patch_face_px / (p.face_search_ratio_min * p.head_width_m);
    const double box_m = std::max(p.face_search_ratio_max, p.face_ratio_max) * p.head_width_m;
    const double band_m2 = 2 * (0.5 * p.face_box_multiple + 0.5) * box_m * (p.face_z_max_m - p.face_z_min_m + box_m);
    ASSERT_GT(s.cascade_passes, 0);
    EXPECT_LT(s.search_pixels / s.cascade_passes, 1.15 * band_m2 * px_per_m * px_per_m);
    EXPECT_LT(s.search_pixels / s.cascade_passes, 640 * 480 / 3);
  }
}

// Occlusion rule: a face sized for a track at 3.2 m, on its line of sight, is verified;
// with a second track 1.4 m nearer whose body the ray passes (0.2 m from it) the face is
// matched to that nearer track instead, where check 2 rejects it (the box is a head at
// 3.2 m, not at 1.8 m); a nearer track 0.6 m off the ray does not occlude.
TEST(Verifier, ANearerBodyOnTheLineOfSightOccludesTheTrackBehind) {
  const Eigen::Vector2d c = camera_pose().translation().head<2>();
  const Eigen::Vector3d face(3.2, 0.3, 1.6);
  const double depth = 3.2 - camera_pose().translation().x();
  const auto img = composite("astronaut.png", "haarcascade_frontalface_default.xml", false, head_px(depth), project(face));
  const Eigen::Vector2d dir = (face.head<2>() - c).normalized(), side(-dir.y(), dir.x());
  const Eigen::Vector2d near_on_ray = c + dir * ((Eigen::Vector2d(1.8, 0.0) - c).dot(dir));
  VerifierParams p;
  p.upper_body_detector = "none";
  ASSERT_GT(p.body_radius_m, 0.2);
  {
    Verifier v(p);
    EXPECT_EQ(count(v.process(img, camera_pose(), {track(1, 3.2, 0.3)}), 1, Verification::Cue::kFrontalFace), 1);
  }
  {
    Verifier v(p);
    const Eigen::Vector2d n = near_on_ray + 0.2 * side;
    const auto out = v.process(img, camera_pose(), {track(1, 3.2, 0.3), track(2, n.x(), n.y())});
    EXPECT_TRUE(out.empty());
    EXPECT_GE(v.last_stats().faces_rematched_occluded, 1);
    const auto& st = v.last_stats();
    EXPECT_GE(st.faces_rejected_scale + st.faces_rejected_position + st.faces_rejected_height, 1);
  }
  {
    Verifier v(p);
    const Eigen::Vector2d n = near_on_ray + 0.6 * side;
    const auto out = v.process(img, camera_pose(), {track(1, 3.2, 0.3), track(2, n.x(), n.y())});
    EXPECT_EQ(count(out, 1, Verification::Cue::kFrontalFace), 1);
    EXPECT_EQ(v.last_stats().faces_rematched_occluded, 0);
  }
  {
    // a track nearer by less than a body radius (beside the person) does not occlude
    Verifier v(p);
    const Eigen::Vector2d n = c + dir * ((Eigen::Vector2d(3.05, 0.0) - c).dot(dir)) + 0.2 * side;
    EXPECT_EQ(count(v.process(img, camera_pose(), {track(1, 3.2, 0.3), track(2, n.x(), n.y())}), 1,
                    Verification::Cue::kFrontalFace), 1);
  }
}

namespace {
// Recall on real-photo composites (docs/eval/verify.md): the frontal photos (astronaut,
// Grace Hopper) at 1.2-4 m and two lateral offsets, the profile photo (camera.png) at
// 1.2-4 m, both ways round, at standing and seated face heights. Each composite gets a
// fresh Verifier with default params (or p) and one track, searched once per frame.
struct CompositeRecall {
  int frontal = 0, frontal_n = 0;            // frontal photos verified within one cycle (6 searches)
  int profile = 0, profile2 = 0, profile_n = 0;  // profile photo: within one cycle / two cycles
  double profile_ratio_min = 9, profile_ratio_max = 0;  // box / head width of the profile verifications
  std::vector<std::string> missed;
};

CompositeRecall composite_recall(const VerifierParams& p) {
  CompositeRecall r;
  Verifier v(p);  // one Verifier, a new track id per composite (its memory is per id)
  std::uint32_t id = 0;
  hal::Time stamp{};
  auto first_verification = [&](hal::ColourImage img, Track t, int frames, double* ratio) {
    t.id = ++id;
    for (int frame = 0; frame < frames; ++frame) {
      stamp += std::chrono::milliseconds(33);
      img.header.stamp = stamp;
      for (const auto& o : v.process(img, camera_pose(), {t}))
        if (o.track_id == t.id && o.cue != Verification::Cue::kUpperBody) {
          if (ratio) *ratio = o.scale_ratio;
          return frame;
        }
    }
    return -1;
  };
  for (const std::string photo : {"astronaut.png", "grace_hopper.jpg"})
    for (const double d : {1.2, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0})
      for (const double y : {-0.4, 0.3}) {
        const double depth = d - camera_pose().translation().x();
        const auto img = composite(photo, "haarcascade_frontalface_default.xml", false, head_px(depth),
                                   project({d, y, 1.55}));
        ++r.frontal_n;
        if (first_verification(img, track(1, d + 0.05, y), 6, nullptr) >= 0) {
          ++r.frontal;
        } else {
          r.missed.push_back(photo + " " + std::to_string(d) + " m, y " + std::to_string(y));
        }
      }
  for (const double d : {1.2, 1.8, 2.5, 3.2, 4.0})
    for (const bool mirror : {false, true})
      for (const double z : {1.5, 1.2}) {
        const double depth = d - camera_pose().translation().x();
        const double y = mirror ? 0.25 : -0.25;
        const auto img = composite("camera.png", "haarcascade_profileface.xml", mirror, head_px(depth), project({d, y, z}));
        ++r.profile_n;
        double ratio = 0;
        const int f = first_verification(img, track(1, d + 0.05, y), 12, &ratio);
        r.profile += f >= 0 && f < 6;
        r.profile2 += f >= 0;
        if (f >= 0) {
          r.profile_ratio_min = std::min(r.profile_ratio_min, ratio);
          r.profile_ratio_max = std::max(r.profile_ratio_max, ratio);
        } else {
          r.missed.push_back("camera.png " + std::to_string(d) + " m, z " + std::to_string(z) + ", mirror " +
                             std::to_string(mirror));
        }
      }
  return r;
}
}  // namespace

// The default params on the real-photo composites: frontal faces within one cycle of
// searches, the profile photo within two (figures: docs/eval/verify.md).
TEST(Verifier, RealPhotoCompositesAreVerifiedWithinACycle) {
  const CompositeRecall r = composite_recall(VerifierParams{});
  std::printf("FIGURE real-photo composites: frontal %d/%d within one cycle; profile %d/%d within one cycle, "
              "%d/%d within two (box/head %.2f-%.2f)\n",
              r.frontal, r.frontal_n, r.profile, r.profile_n, r.profile2, r.profile_n, r.profile_ratio_min,
              r.profile_ratio_max);
  for (const auto& m : r.missed) std::printf("  missed: %s\n", m.c_str());
  // measured 28/28, 17/20 and 19/20 (before the profile window 1.0-1.6 x head: 28, 12, 17)
  EXPECT_GE(r.frontal, 27);
  EXPECT_GE(r.profile, 15);
  EXPECT_GE(r.profile2, 18);
}
