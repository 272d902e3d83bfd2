#include "core/pointing/pointing_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace att::core::pointing {

CascadePaths default_cascades() {
  return {"/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml",
          "/usr/share/opencv4/haarcascades/haarcascade_profileface.xml"};
}

namespace {
PhaseHmm load_model(const std::string& path) { return path.empty() ? PhaseHmm::default_model() : PhaseHmm::load(path); }
Eigen::Vector3d d3(const Eigen::Vector3f& v) { return v.cast<double>(); }
constexpr double kHeadCentreToTopM = 0.12;  // head centre to the top of the head (adult average)
}  // namespace

PointingPipeline::PointingPipeline(PointingParams params, const std::string& model_path, const CascadePaths& cascades)
    : PointingPipeline(params, load_model(model_path), cascades) {}

PointingPipeline::PointingPipeline(PointingParams params, PhaseHmm model, const CascadePaths& cascades)
    : p_(params),
      det_(params.phase, params.target, std::move(model)),
      head_(params.head, cascades.frontal, cascades.profile),
      seg_(params.body),
      hand_filter_(params.phase.hand_median_frames, params.phase.velocity_window_frames) {
  reset();
}

void PointingPipeline::reset() {
  head_.reset();
  det_.reset();
  hand_filter_.reset();
  no_arm_frames_ = 0;
  last_ = FrameResult{};
}

void PointingPipeline::seed_head(const Eigen::Vector3d& head_odom, const Eigen::Isometry3d& odom_T_optical) {
  head_.seed((odom_T_optical.inverse() * head_odom).cast<float>());
}

std::optional<PointingGesture> PointingPipeline::process(const hal::TofFrame& frame,
                                                         const Eigen::Isometry3d& odom_T_optical) {
  last_.stamp = frame.header.stamp;
  last_.odom_T_optical = odom_T_optical;
  last_.body_ok = last_.arm_ok = false;
  last_.features = Features{};
  make_cloud(frame, cloud_, p_.body.depth_median_px, p_.body.min_amplitude_at_1m);
  intr_ = frame.intrinsics;
  amp_store_.resize(cloud_.points.size());
  std::copy_n(frame.amplitude.begin(), std::min(frame.amplitude.size(), amp_store_.size()), amp_store_.begin());
  const Eigen::Vector3f up = (odom_T_optical.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
  std::optional<Eigen::Vector3f> prefer;
  if (attended_head_) prefer = (odom_T_optical.inverse() * *attended_head_).cast<float>();
  head_.set_camera_height(static_cast<float>(odom_T_optical.translation().z()));
  last_.head = head_.update(frame, cloud_, up, prefer);

  const double t = hal::to_seconds(frame.header.stamp);
  if (last_.head.valid && !last_.head.stale) {
    // Body height for the anatomical elbow: head centroid height above the odom floor
    // plus the head's upper half.
    const double head_z = (odom_T_optical * d3(last_.head.centroid)).z();
    seg_.set_body_height(head_z > 0.5 ? static_cast<float>(head_z + kHeadCentreToTopM) : 0.f);
    seg_.segment(cloud_, frame.intrinsics, last_.head.centroid, up, body_);
    if (body_.ok && body_.above_head_points > p_.head.max_body_share_above * body_.body_points) {
      // Implausible head (body above it): drop it, the face detector runs again next frame.
      head_.reset();
      last_.head.valid = false;
      body_.ok = false;
      body_.arms.clear();
      body_.pointing_arm = -1;
    }
    last_.body_ok = body_.ok;
    if (body_.ok && body_.pointing_arm >= 0) {
      last_.arm = body_.arms[static_cast<std::size_t>(body_.pointing_arm)];
      last_.arm_ok = true;
    }
  } else {
    body_.ok = false;
    body_.arms.clear();
    body_.pointing_arm = -1;
  }

  Features& f = last_.features;
  if (last_.arm_ok) {
    const Eigen::Vector3d hand = odom_T_optical * d3(last_.arm.hand);
    const Eigen::Vector3d head = odom_T_optical * d3(head_centre_optical());
    const Eigen::Vector3d elbow = odom_T_optical * d3(last_.arm.elbow);
    f.valid = true;
    f.phi_rad = last_.arm.phi_rad;
    // r and the hand speed from the filtered hand (HandFilter; odom frame, so head motion
    // does not count; the window grows with the hand's range). A frame without an arm
    // restarts the filter, as the raw speed did.
    if (no_arm_frames_ > 0) hand_filter_.reset();
    no_arm_frames_ = 0;
    const int window = HandFilter::window_for_range(p_.phase.hand_median_frames, p_.phase.hand_median_ref_range_m,
                                                    last_.arm.hand.norm());
    const Eigen::Vector3d& hand_f = hand_filter_.add(hand, t, window);
    f.r_m = (hand_f - head).norm();
    f.v_m_s = hand_filter_.speed_m_s();
    last_.eye_hand_odom.origin_m = head;
    last_.eye_hand_odom.direction = (hand - head).normalized();
    last_.elbow_hand_odom.origin_m = elbow;
    last_.elbow_hand_odom.direction = (hand - elbow).normalized();
  } else {
    no_arm_frames_ = std::min(no_arm_frames_ + 1, 1 << 20);
  }

  ArmObservation& o = last_.observation;
  o.stamp = frame.header.stamp;
  o.seq = frame.header.seq;
  o.features = f;
  if (f.valid) {
    o.head_m = odom_T_optical * d3(head_centre_optical());
    o.hand_m = odom_T_optical * d3(last_.arm.hand);
    o.elbow_m = odom_T_optical * d3(last_.arm.elbow);
    o.shoulder_m = odom_T_optical * d3(last_.arm.shoulder);
  }
  o.hand_at_border = f.valid && last_.arm.hand_at_border;
  o.arm_border_points = f.valid ? last_.arm.border_points : 0;
  o.hand_cut = f.valid && last_.arm.hand_cut;
  o.hand_range_m = f.valid ? static_cast<double>(last_.arm.hand.norm()) : 0.0;
  auto g = det_.update(o, targets_);
  last_.phase = det_.phase();
  last_.phase_posterior = det_.posterior();
  return g;
}

Eigen::Vector3f PointingPipeline::head_centre_optical() const {
  const Eigen::Vector3f& c = last_.head.centroid;
  const float n = c.norm();
  if (n < 1e-3f) return c;
  return c * (1.f + static_cast<float>(p_.head.centre_depth_offset_m) / n);
}

// ------------------------------------------------------------------ debug view ----

cv::Mat PointingPipeline::debug_image() const {
  const int w = cloud_.width, h = cloud_.height;
  if (w == 0 || h == 0) return cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0));
  const int s = std::max(1, 400 / h);
  const cv::Size panel(w * s, h * s);
  // (a) amplitude with the face box / tracked head.
  cv::Mat amp(h, w, CV_8UC1, cv::Scalar(0));
  float hi = 1e-9f;
  for (std::size_t i = 0; i < cloud_.points.size(); ++i) hi = std::max(hi, amp_store_[i]);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      amp.at<std::uint8_t>(v, u) =
          static_cast<std::uint8_t>(std::clamp(std::sqrt(amp_store_[static_cast<std::size_t>(v) * w + u] / hi) * 255.f, 0.f, 255.f));
  cv::Mat a, a3;
  cv::resize(amp, a, panel, 0, 0, cv::INTER_NEAREST);
  cv::cvtColor(a, a3, cv::COLOR_GRAY2BGR);
  const HeadState& hs = last_.head;
  if (hs.valid && !hs.face_box.empty())
    cv::rectangle(a3, cv::Rect(hs.face_box.x * s, hs.face_box.y * s, hs.face_box.width * s, hs.face_box.height * s),
                  cv::Scalar(0, 255, 0), 2);
  auto project = [&](const Eigen::Vector3f& p) {
    return cv::Point(static_cast<int>((intr_.fx * p.x() / p.z() + intr_.cx) * s),
                     static_cast<int>((intr_.fy * p.y() / p.z() + intr_.cy) * s));
  };
  if (hs.valid && hs.centroid.z() > 0) cv::circle(a3, project(hs.centroid), 4, cv::Scalar(0, 255, 255), -1);
  cv::putText(a3, hs.valid ? (hs.from_face ? "face" : "tracked") : "no head", cv::Point(5, 18), cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(0, 255, 0), 1);

  // (b) segmentation.
  const cv::Vec3b colours[] = {{0, 0, 0},     {150, 150, 150}, {200, 120, 40}, {0, 220, 220},
                               {60, 60, 230}, {60, 200, 60},   {230, 60, 230}, {60, 160, 250}};
  cv::Mat lab(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  if (body_.label.size() == static_cast<std::size_t>(w) * h) {
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const std::uint8_t l = body_.label[static_cast<std::size_t>(v) * w + u];
        cv::Vec3b c = l == kLabelEdge ? cv::Vec3b(255, 0, 255) : colours[std::min<int>(l, 7)];
        if (l == kLabelNone && cloud_.ok(u, v)) c = cv::Vec3b(40, 40, 40);
        lab.at<cv::Vec3b>(v, u) = c;
      }
  }
  cv::Mat b;
  cv::resize(lab, b, panel, 0, 0, cv::INTER_NEAREST);
  cv::putText(b, "body / abdomen / arms / jump edges", cv::Point(5, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(255, 255, 255), 1);

  // (c) 3D view: body points seen from 45 deg to the side, orthographic, head-centred.
  cv::Mat c3(panel, CV_8UC3, cv::Scalar(20, 20, 20));
  if (hs.valid && body_.ok) {
    const Eigen::Vector3f up = (last_.odom_T_optical.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
    Eigen::Vector3f fwd = Eigen::Vector3f::UnitZ() - up * up.z();
    fwd.normalize();
    const Eigen::Vector3f lat = up.cross(fwd);
    const Eigen::Vector3f view_x = (0.707f * lat + 0.707f * fwd).normalized();
    const float scale = static_cast<float>(panel.height) / 2.2f;
    const Eigen::Vector3f o = hs.centroid;
    auto pv = [&](const Eigen::Vector3f& p) {
      const Eigen::Vector3f d = p - o;
      return cv::Point(static_cast<int>(panel.width / 2 + d.dot(view_x) * scale),
                       static_cast<int>(panel.height * 0.25f - d.dot(up) * scale));
    };
    for (std::size_t i = 0; i < body_.label.size(); ++i) {
      const std::uint8_t l = body_.label[i];
      if (l == kLabelNone || l == kLabelEdge) continue;
      const cv::Point q = pv(cloud_.points[i]);
      if (q.x >= 0 && q.y >= 0 && q.x < panel.width && q.y < panel.height) c3.at<cv::Vec3b>(q) = colours[std::min<int>(l, 7)];
    }
    if (last_.arm_ok) {
      const Arm& arm = last_.arm;
      const Eigen::Vector3f eh = (arm.hand - hs.centroid).normalized(), el = (arm.hand - arm.elbow).normalized();
      cv::line(c3, pv(hs.centroid), pv(arm.hand + 1.5f * eh), cv::Scalar(255, 80, 0), 2);   // eye-hand: blue
      cv::line(c3, pv(arm.elbow), pv(arm.hand + 1.5f * el), cv::Scalar(0, 0, 255), 2);      // elbow-hand: red
      cv::circle(c3, pv(arm.shoulder), 5, cv::Scalar(255, 255, 0), -1);
      cv::circle(c3, pv(arm.elbow), 5, cv::Scalar(0, 255, 0), -1);
      cv::circle(c3, pv(arm.hand), 5, cv::Scalar(0, 0, 255), -1);
    }
    cv::circle(c3, pv(hs.centroid), 6, cv::Scalar(0, 255, 255), -1);
  }
  char txt[128];
  std::snprintf(txt, sizeof txt, "%s  r=%.2f phi=%.0f v=%.2f", to_string(last_.phase), last_.features.r_m,
                last_.features.phi_rad * 57.2958, last_.features.v_m_s);
  cv::putText(c3, txt, cv::Point(5, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1);
  cv::Mat out;
  cv::hconcat(std::vector<cv::Mat>{a3, b, c3}, out);
  return out;
}

bool PointingPipeline::write_debug_png(const std::string& path) const {
  try {
    return cv::imwrite(path, debug_image());
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace att::core::pointing
