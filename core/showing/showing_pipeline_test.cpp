// End-to-end on synthetic frames: a person raises an object, holds it, the pipeline
// reports it once with the right name, position and size.
#include "core/showing/showing_pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "core/showing/synthetic.hpp"
#include "core/showing/synthetic_colour.hpp"

namespace att::core::showing {
namespace {

const std::string kObjects = std::string(ATT_SOURCE_ROOT) + "/config/objects";

hal::Intrinsics colour_intrinsics() { return hal::intrinsics_from_fov(640, 480, 60.0); }

// Colour image from the same viewpoint as the ToF camera (identity extrinsics): the
// texture is warped onto the projection of the object's front face.
void render_colour(const cv::Mat& texture, const Eigen::Vector3d& centre, const Eigen::Vector3d& size,
                   double brightness, hal::ColourImage& out) {
  out.intrinsics = colour_intrinsics();
  const auto& k = out.intrinsics;
  cv::Mat img(k.height, k.width, CV_8UC3, cv::Scalar(100, 105, 110));
  cv::rectangle(img, {220, 60}, {420, 480}, cv::Scalar(60, 60, 160), cv::FILLED);  // shirt
  const double z = centre.z() - size.z() / 2;
  auto px = [&](double x, double y) {
    return cv::Point2f(static_cast<float>(k.fx * x / z + k.cx), static_cast<float>(k.fy * y / z + k.cy));
  };
  const double x0 = centre.x() - size.x() / 2, x1 = centre.x() + size.x() / 2;
  const double y0 = centre.y() - size.y() / 2, y1 = centre.y() + size.y() / 2;
  const std::vector<cv::Point2f> dst = {px(x0, y0), px(x1, y0), px(x1, y1), px(x0, y1)};
  const std::vector<cv::Point2f> src = {{0, 0}, {float(texture.cols), 0}, {float(texture.cols), float(texture.rows)},
                                        {0, float(texture.rows)}};
  cv::Mat tex;
  texture.convertTo(tex, -1, brightness, 0);
  cv::Mat warped, m;
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::warpPerspective(tex, warped, H, img.size(), cv::INTER_AREA);
  cv::warpPerspective(cv::Mat(texture.size(), CV_8U, cv::Scalar(255)), m, H, img.size(), cv::INTER_NEAREST);
  warped.copyTo(img, m);
  out.bgr.assign(img.data, img.data + img.total() * 3);
}

struct ShowRun {
  int events = 0;
  std::optional<ShowingGesture> first;
  double first_t = -1;
  bool gaze_seen = false;
};

// colour_on_demand: colour only when wants_colour() (as attention-eval renders it);
// dropout: the object vanishes from the depth image for one frame right after the hold
// started (a flicker of the segmentation).
ShowRun run(ShowingPipeline& pipe, const std::string& name, const Eigen::Vector3d& size, bool with_colour = true,
            bool colour_on_demand = false, bool dropout = false) {
  const cv::Mat tex = cv::imread(kObjects + "/" + name + ".png");
  EXPECT_FALSE(tex.empty());
  const auto T = synthetic::camera_pose(1.4);
  const Eigen::Vector3d head_odom(1.45, 0, 1.63);
  ShowRun r;
  hal::TofFrame f;
  hal::ColourImage c;
  bool dropped = false, drop_now = false;
  for (int k = 0; k < 75; ++k) {  // 2.5 s at 30 Hz: raise for 1 s, hold 1.5 s
    const double t = k / 30.0;
    const double y = t < 1.0 ? 0.45 - 0.3 * t : 0.15;  // object rises from hip to chest
    const Eigen::Vector3d centre(0.02, y, 1.0);
    synthetic::render(synthetic::person_with_object(1.4, 2.6, centre, size, /*with_object=*/!drop_now), 1.4, 0.003,
                      static_cast<unsigned>(k), f);
    f.header.stamp = hal::time_from_seconds(10.0 + t);
    render_colour(tex, centre, size, 1.0, c);
    const bool give = with_colour && (!colour_on_demand || pipe.wants_colour());
    auto g = pipe.process(f, give ? &c : nullptr, T, Eigen::Isometry3d::Identity(), head_odom);
    drop_now = dropout && !dropped && pipe.wants_colour();  // the frame after the hold started
    dropped |= drop_now;
    r.gaze_seen |= pipe.gaze_points().size() == 2;
    if (g) {
      if (!r.first) r.first = g, r.first_t = t;
      ++r.events;
    }
  }
  return r;
}

ObjectDatabase database() {
  return ObjectDatabase::from_folder(kObjects, RecogniseParams{}, {"detergent", "ketchup", "sponge"});
}

TEST(ShowingPipeline, RaisedAndHeldObjectIsReportedOnceWithNamePositionAndSize) {
  ShowingParams p;
  ShowingPipeline pipe(p, database());
  const Eigen::Vector3d size(0.19, 0.28, 0.07);
  const ShowRun r = run(pipe, "cornflakes", size);
  EXPECT_EQ(r.events, 1);
  ASSERT_TRUE(r.first);
  EXPECT_EQ(r.first->object, "cornflakes");
  EXPECT_TRUE(r.first->known);
  EXPECT_GE(r.first->held_s, p.track.hold_time_s);
  // Not (much) before the hold time: the still window may begin in the last 2 cm of the raise.
  EXPECT_GT(r.first_t, 1.0 + 0.7 * p.track.hold_time_s);
  EXPECT_NEAR(r.first->position_odom_m.x(), 0.97, 0.05);
  EXPECT_NEAR(r.first->position_odom_m.z(), 1.4 - 0.15, 0.05);
  EXPECT_NEAR(r.first->size_m[0], 0.28, 0.04);
  EXPECT_TRUE(r.gaze_seen);
  const cv::Mat dbg = pipe.debug_view();
  EXPECT_FALSE(dbg.empty());
  EXPECT_EQ(dbg.type(), CV_8UC3);
}

TEST(ShowingPipeline, UnknownObjectAndMissingColourGiveUnknown) {
  ShowingPipeline pipe(ShowingParams{}, database());
  const ShowRun r = run(pipe, "detergent", {0.16, 0.24, 0.08});
  ASSERT_TRUE(r.first);
  EXPECT_EQ(r.first->object, "unknown");
  EXPECT_FALSE(r.first->best_guess.empty());
  pipe.reset();
  const ShowRun r2 = run(pipe, "milk", {0.075, 0.2, 0.075}, /*with_colour=*/false);
  ASSERT_TRUE(r2.first);
  EXPECT_EQ(r2.first->object, "unknown");
  EXPECT_FALSE(r2.first->had_colour);
}

// A hold that breaks off for one frame right after it started, before any colour frame
// was tried (attention-eval gives colour only on wants_colour()): the recognition stays
// pending and the next hold gets the colour frames (it reported "unknown" without any
// recognition, attention-eval showing seed 1's two colas).
TEST(ShowingPipeline, AHoldBrokenBeforeAnyColourFrameIsRecognisedOnTheNextHold) {
  ShowingParams p;
  ShowingPipeline pipe(p, database());
  const Eigen::Vector3d size(0.19, 0.28, 0.07);
  const ShowRun r = run(pipe, "cornflakes", size, /*with_colour=*/true, /*colour_on_demand=*/true, /*dropout=*/true);
  ASSERT_TRUE(r.first);
  EXPECT_EQ(r.events, 1);
  EXPECT_TRUE(r.first->had_colour);
  EXPECT_EQ(r.first->object, "cornflakes");
}

// The colour mask is made of the object's points, not of the whole cluster: a can (front
// at 0.80 m) with the forearm behind and below it (0.88-0.95 m deep) in the same cluster.
TEST(ShowingPipeline, ColourMaskLeavesOutTheForearmBehindTheObject) {
  ShowingPipeline pipe(ShowingParams{}, database());
  const hal::Intrinsics tk = hal::intrinsics_from_fov(176, 144, 43.6, 34.6);
  Cluster c;
  auto add = [&](int u, int v, float z) {
    c.points.emplace_back(static_cast<float>((u - tk.cx) / tk.fx) * z, static_cast<float>((v - tk.cy) / tk.fy) * z, z);
    c.pixels.push_back(v * tk.width + u);
  };
  for (int v = 50; v < 80; ++v)  // the can: 16 x 30 ToF pixels, curved front 0.80-0.83 m
    for (int u = 80; u < 96; ++u) add(u, v, 0.80f + 0.03f * std::abs(u - 87.5f) / 8.f);
  for (int v = 80; v < 100; ++v)  // the forearm below it, going back
    for (int u = 84; u < 100; ++u) add(u, v, 0.88f + 0.004f * static_cast<float>(v - 80));
  c.box = fit_box(c.points);
  hal::ColourImage img;
  img.intrinsics = colour_intrinsics();
  img.bgr.assign(static_cast<std::size_t>(img.intrinsics.width * img.intrinsics.height * 3), 100);
  cv::Rect roi;
  cv::Mat mask;
  ASSERT_TRUE(pipe.project(c, img, Eigen::Isometry3d::Identity(), roi, mask));
  // Where the can and the forearm project (same viewpoint, colour fx = 554 vs ToF 220).
  const double s = img.intrinsics.fx / tk.fx;
  auto colour_px = [&](double u, double v) {
    return cv::Point(static_cast<int>(std::lround((u - tk.cx) * s + img.intrinsics.cx)) - roi.x,
                     static_cast<int>(std::lround((v - tk.cy) * s + img.intrinsics.cy)) - roi.y);
  };
  const cv::Point can_centre = colour_px(88, 65), arm_centre = colour_px(92, 92);
  ASSERT_TRUE(cv::Rect({}, mask.size()).contains(can_centre));
  EXPECT_EQ(mask.at<std::uint8_t>(can_centre), 255);
  // The forearm is outside the mask (and mostly outside the region).
  if (cv::Rect({}, mask.size()).contains(arm_centre)) {
    EXPECT_EQ(mask.at<std::uint8_t>(arm_centre), 0);
  }
  EXPECT_LT(roi.br().y, colour_px(92, 88).y + roi.y);
  // The mask is about the can's size: 16 x 30 ToF pixels, grown by the 1 cm margin.
  const double can_area = 16 * s * 30 * s;
  EXPECT_GT(cv::countNonZero(mask), 0.8 * can_area);
  EXPECT_LT(cv::countNonZero(mask), 1.8 * can_area);
}

}  // namespace
}  // namespace att::core::showing
