#include "core/showing/showing_pipeline.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace att::core::showing {

struct ShowingPipeline::Debug {
  int tof_w = 0, tof_h = 0;
  std::vector<float> depth;
  std::vector<std::vector<int>> cluster_pixels;
  std::vector<int> candidate_pixels;
  cv::Mat colour;
  cv::Rect roi;
  cv::Mat mask;  // the recogniser's mask over roi
  std::vector<cv::Point> hull;
  std::string text;
};

ShowingPipeline::ShowingPipeline(ShowingParams p, const std::string& database_path)
    : ShowingPipeline(p, ObjectDatabase::load(database_path)) {}

ShowingPipeline::ShowingPipeline(ShowingParams p, ObjectDatabase db)
    : p_(p), seg_(p.segment), tracker_(p.track), rec_(std::move(db), p.recognise), dbg_(new Debug) {}

ShowingPipeline::~ShowingPipeline() = default;

void ShowingPipeline::reset() {
  tracker_.reset();
  pending_ = false;
  attempts_ = 0;
  best_attempt_.reset();
  gaze_points_.clear();
  last_candidate_.reset();
}

namespace {
// The colour image as a BGR cv::Mat over its buffer (no copy); empty if the buffer does
// not hold width x height pixels.
cv::Mat bgr_view(const hal::ColourImage& colour) {
  const hal::Intrinsics& k = colour.intrinsics;
  if (k.width <= 0 || k.height <= 0 ||
      colour.bgr.size() < static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height) * 3)
    return {};
  return cv::Mat(k.height, k.width, CV_8UC3, const_cast<std::uint8_t*>(colour.bgr.data()));
}
}  // namespace

bool ShowingPipeline::project(const Cluster& c, const hal::ColourImage& colour, const Eigen::Isometry3d& tof_T_colour,
                              cv::Rect& roi, cv::Mat& mask) const {
  const hal::Intrinsics& k = colour.intrinsics;
  if (k.fx <= 0 || bgr_view(colour).empty()) return false;
  if (c.points.size() < 3) return false;
  // The object's own points: the cluster is the object plus the hand and wrist behind it
  // (and a piece of forearm when it reaches into the front layer). The object's visible
  // surface lies within mask_depth_m of its front; the robust front is the 10th
  // percentile of the depths (the finger tips that poke out in front of a held object
  // and flying pixels are fewer than that).
  std::vector<float> zs;
  zs.reserve(c.points.size());
  for (const auto& p : c.points) zs.push_back(p.z());
  const std::size_t k10 = zs.size() / 10;
  std::nth_element(zs.begin(), zs.begin() + static_cast<long>(k10), zs.end());
  const float z_far = zs[k10] + static_cast<float>(p_.recognise.mask_depth_m);
  std::size_t n_front = 0;
  for (const auto& p : c.points) n_front += p.z() <= z_far;
  const bool use_all = static_cast<int>(n_front) < std::max(3, p_.segment.min_cluster_pixels);
  const Eigen::Isometry3d colour_T_tof = tof_T_colour.inverse();
  std::vector<cv::Point2f> px;
  std::vector<std::pair<int, int>> by_pixel;  // (ToF pixel, index into px)
  px.reserve(c.points.size());
  by_pixel.reserve(c.points.size());
  double z_mean = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3f& p = c.points[i];
    if (!use_all && p.z() > z_far) continue;
    const Eigen::Vector3d q = colour_T_tof * p.cast<double>();
    if (q.z() <= 0.05) continue;
    if (i < c.pixels.size()) by_pixel.emplace_back(c.pixels[i], static_cast<int>(px.size()));
    px.emplace_back(static_cast<float>(k.fx * q.x() / q.z() + k.cx), static_cast<float>(k.fy * q.y() / q.z() + k.cy));
    z_mean += q.z();
  }
  if (px.size() < 3) return false;
  z_mean /= static_cast<double>(px.size());
  const double margin_px = k.fx * p_.recognise.roi_margin_m / z_mean;
  const int margin = std::max(2, static_cast<int>(std::lround(margin_px)));
  const cv::Rect bb = cv::boundingRect(px);
  const cv::Rect r(bb.x - margin, bb.y - margin, bb.width + 2 * margin, bb.height + 2 * margin);
  const cv::Rect img(0, 0, k.width, k.height);
  const cv::Rect clipped = r & img;
  if (clipped.area() < 0.5 * r.area() || clipped.width < 8 || clipped.height < 8) return false;
  roi = clipped;
  // Mask: the object's points splatted with their footprint, closed (fills the gaps
  // between ToF samples and invalid pixels on dark print), then grown by the margin.
  // Not the convex hull of the whole cluster: that took the forearm and the sleeve.
  // A ToF pixel's footprint in the colour image: the median colour-pixel distance
  // between horizontally adjacent ToF pixels of the object.
  std::sort(by_pixel.begin(), by_pixel.end());
  std::vector<float> steps;
  for (std::size_t i = 1; i < by_pixel.size(); ++i)
    if (by_pixel[i].first == by_pixel[i - 1].first + 1)
      steps.push_back(static_cast<float>(cv::norm(px[static_cast<std::size_t>(by_pixel[i].second)] -
                                                  px[static_cast<std::size_t>(by_pixel[i - 1].second)])));
  double foot = 2.0;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
    foot = std::clamp(static_cast<double>(steps[steps.size() / 2]), 1.0, 20.0);
  }
  const int rad = std::max(1, static_cast<int>(std::ceil(0.6 * foot)));
  mask = cv::Mat::zeros(roi.size(), CV_8U);
  for (const auto& q : px)
    cv::circle(mask, cv::Point(cvRound(q.x) - roi.x, cvRound(q.y) - roi.y), rad, cv::Scalar(255), cv::FILLED);
  const int close = 2 * static_cast<int>(std::ceil(foot)) + 1;
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {close, close}));
  cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * margin + 1, 2 * margin + 1}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  dbg_->hull.clear();
  std::size_t biggest = 0;
  for (std::size_t i = 0; i < contours.size(); ++i)
    if (contours[i].size() > contours[biggest].size()) biggest = i;
  if (!contours.empty()) {
    dbg_->hull = contours[biggest];
    for (auto& h : dbg_->hull) h += roi.tl();
  }
  return true;
}

std::optional<ShowingGesture> ShowingPipeline::process(const hal::TofFrame& tof, const hal::ColourImage* colour,
                                                       const Eigen::Isometry3d& odom_T_tof,
                                                       const Eigen::Isometry3d& tof_T_colour,
                                                       std::optional<Eigen::Vector3d> head_odom) {
  const hal::Time t = tof.header.stamp;
  const Cluster* cand = seg_.candidate(tof, odom_T_tof, head_odom);
  std::optional<Eigen::Vector3d> z;
  if (cand) z = cand->centroid_odom;
  // A candidate that is not the tracked one does not count (gate inside the tracker).
  const auto ev = tracker_.update(t, z);
  const bool associated = cand && tracker_.tracking() && (cand->centroid_odom - tracker_.position()).norm() < p_.track.gate_m;
  if (cand && associated) last_candidate_ = *cand; else if (!tracker_.tracking()) last_candidate_.reset();

  // Debug copy (cheap: the 176x144 frame).
  dbg_->tof_w = tof.intrinsics.width;
  dbg_->tof_h = tof.intrinsics.height;
  dbg_->depth = tof.depth_m;
  dbg_->cluster_pixels.clear();
  for (const auto& c : seg_.clusters()) dbg_->cluster_pixels.push_back(c.pixels);
  dbg_->candidate_pixels = cand ? cand->pixels : std::vector<int>{};

  gaze_points_.clear();
  if (tracker_.tracking()) {
    if (head_odom) gaze_points_.push_back(*head_odom);
    gaze_points_.push_back(tracker_.position());
  }

  if (ev == HoldTracker::Event::kHoldStarted) {
    pending_ = true;
    attempts_ = 0;
    best_attempt_.reset();
    // the debug view shows this gesture only (not an earlier gesture's colour frame)
    last_recognition_.reset();
    dbg_->colour.release();
    dbg_->roi = cv::Rect();
    dbg_->mask.release();
  }
  if (!pending_) return std::nullopt;
  if (!tracker_.holding() || !cand || !associated) {
    // The hold broke off before any colour frame was tried (the hold's first frame comes
    // without one: wants_colour() turns true with it): keep the recognition pending while
    // the candidate is still tracked; the next hold of it gets the colour frames.
    if (best_attempt_ && !best_attempt_->had_colour && tracker_.tracking()) return std::nullopt;
    // The hold ended before a confident recognition: report the best attempt.
    pending_ = false;
    auto g = best_attempt_;
    best_attempt_.reset();
    return g;
  }
  ShowingGesture g;
  g.stamp = t;
  g.object = "unknown";
  g.position_odom_m = odom_T_tof * cand->box.centre;
  g.size_m = cand->box.extents_m;
  g.held_s = tracker_.held_s();
  g.tracked_s = tracker_.tracked_s();
  cv::Rect roi;
  cv::Mat mask;
  const cv::Mat img = colour ? bgr_view(*colour) : cv::Mat();
  if (!img.empty() && project(*cand, *colour, tof_T_colour, roi, mask)) {
    // Elevation of the colour camera's view onto the object (upright cylinder labels).
    const Eigen::Vector3d cam = (odom_T_tof * tof_T_colour).translation();
    const Eigen::Vector3d obj = g.position_odom_m;
    const double elevation = std::atan2(cam.z() - obj.z(), (cam - obj).head<2>().norm());
    const Recognition r = rec_.recognise(img(roi), mask, elevation);
    last_attempt_ = r;
    ++recognitions_run_;
    g.had_colour = true;
    g.best_guess = r.best_guess;
    g.score = r.score;
    g.known = r.known;
    g.object = r.name;
    g.inliers = r.inliers;
    g.histogram_similarity = r.histogram_similarity;
    if (!best_attempt_ || g.score > best_attempt_->score) {
      last_recognition_ = r;
      dbg_->colour = img.clone();
      dbg_->roi = roi;
      dbg_->mask = mask.clone();
    }
  } else if (!img.empty() && !last_recognition_) {
    // no region to recognise (the object's box does not project into the colour image):
    // the debug view shows the frame as it is, without a region
    dbg_->colour = img.clone();
    dbg_->roi = cv::Rect();
    dbg_->mask.release();
  }
  ++attempts_;
  if (!best_attempt_ || g.score > best_attempt_->score || (g.known && !best_attempt_->known)) best_attempt_ = g;
  dbg_->text = best_attempt_->object + " (" + best_attempt_->best_guess + " " +
               std::to_string(static_cast<int>(100 * best_attempt_->score)) + "%)";
  if (g.known || attempts_ >= std::max(1, p_.recognise.attempts)) {
    pending_ = false;
    auto out = g.known ? g : *best_attempt_;
    out.stamp = t;
    best_attempt_.reset();
    return out;
  }
  return std::nullopt;
}

cv::Mat ShowingPipeline::debug_view() const {
  const Debug& d = *dbg_;
  const int scale = 3;
  cv::Mat left;
  if (d.tof_w > 0 && d.depth.size() >= static_cast<std::size_t>(d.tof_w * d.tof_h)) {
    cv::Mat depth(d.tof_h, d.tof_w, CV_32F, const_cast<float*>(d.depth.data()));
    cv::Mat d8;
    depth.convertTo(d8, CV_8U, 255.0 / 4.0);
    cv::cvtColor(d8, left, cv::COLOR_GRAY2BGR);
    for (const auto& px : d.cluster_pixels)
      for (int i : px) left.at<cv::Vec3b>(i / d.tof_w, i % d.tof_w) = cv::Vec3b(160, 80, 80);
    for (int i : d.candidate_pixels) left.at<cv::Vec3b>(i / d.tof_w, i % d.tof_w) = cv::Vec3b(0, 220, 0);
    cv::resize(left, left, {}, scale, scale, cv::INTER_NEAREST);
  } else {
    left = cv::Mat::zeros(144 * scale, 176 * scale, CV_8UC3);
  }
  cv::Mat right;
  if (!d.colour.empty()) {
    right = d.colour.clone();
    if (!d.hull.empty()) cv::polylines(right, d.hull, true, cv::Scalar(0, 255, 0), 1);
    cv::rectangle(right, d.roi, cv::Scalar(0, 255, 255), 1);
    if (last_recognition_)
      for (const auto& q : last_recognition_->query_points)
        cv::circle(right, cv::Point2f(q.x + static_cast<float>(d.roi.x), q.y + static_cast<float>(d.roi.y)), 2,
                   cv::Scalar(255, 0, 255), cv::FILLED);
    cv::putText(right, d.text, {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 255, 255), 2);
    const double s = static_cast<double>(left.rows) / right.rows;
    cv::resize(right, right, {}, s, s, cv::INTER_AREA);
  } else {
    right = cv::Mat::zeros(left.rows, left.rows * 4 / 3, CV_8UC3);
  }
  // Third panel: the region the recogniser saw, enlarged, pixels outside its mask
  // darkened, with the best guess's inlier features.
  cv::Mat zoom = cv::Mat::zeros(left.rows, left.rows / 2, CV_8UC3);
  if (!d.colour.empty() && d.roi.area() > 0 && (d.roi & cv::Rect(0, 0, d.colour.cols, d.colour.rows)) == d.roi) {
    cv::Mat z = d.colour(d.roi).clone();
    if (d.mask.size() == z.size()) {
      cv::Mat dark = z * 0.35;
      dark.copyTo(z, ~d.mask);
    }
    const double s = std::min(static_cast<double>(zoom.cols) / z.cols, static_cast<double>(zoom.rows) / z.rows);
    cv::resize(z, z, {}, s, s, cv::INTER_NEAREST);
    if (last_recognition_)
      for (const auto& q : last_recognition_->query_points)
        cv::circle(z, cv::Point2f(q.x * static_cast<float>(s), q.y * static_cast<float>(s)), 3, cv::Scalar(255, 0, 255), 1);
    z.copyTo(zoom(cv::Rect(0, 0, z.cols, z.rows)));
  }
  cv::Mat out;
  cv::hconcat(std::vector<cv::Mat>{left, right, zoom}, out);
  return out;
}

}  // namespace att::core::showing
