#include "drivers/camera/v4l2_colour.hpp"
#include "hal/geometry.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <thread>

namespace att::drivers::camera {


V4l2ColourCamera::V4l2ColourCamera(V4l2Params p) : p_(std::move(p)), cap_(std::make_unique<cv::VideoCapture>()) {
  intrinsics_ = hal::intrinsics_from_fov(p_.width, p_.height, p_.hfov_deg);
  if (p_.fx > 0) {
    intrinsics_.fx = p_.fx;
    intrinsics_.fy = p_.fy > 0 ? p_.fy : p_.fx;
    intrinsics_.cx = p_.cx;
    intrinsics_.cy = p_.cy;
  }
  health_.set(hal::HealthState::kFailed, "not opened");
}

V4l2ColourCamera::~V4l2ColourCamera() = default;

bool V4l2ColourCamera::open(std::string& err) {
  cap_->release();
  if (!cap_->open(p_.device, cv::CAP_V4L2)) {
    err = "cannot open " + p_.device + " with V4L2";
    return false;
  }
  cap_->set(cv::CAP_PROP_FRAME_WIDTH, p_.width);
  cap_->set(cv::CAP_PROP_FRAME_HEIGHT, p_.height);
  cap_->set(cv::CAP_PROP_FPS, p_.rate_hz);
  cap_->set(cv::CAP_PROP_BUFFERSIZE, 2);  // keep latency low
  if (p_.exposure >= 0) {
    cap_->set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2_EXPOSURE_MANUAL
    cap_->set(cv::CAP_PROP_EXPOSURE, p_.exposure);
  } else {
    cap_->set(cv::CAP_PROP_AUTO_EXPOSURE, 3);  // V4L2_EXPOSURE_APERTURE_PRIORITY (auto)
  }
  const int w = static_cast<int>(cap_->get(cv::CAP_PROP_FRAME_WIDTH));
  const int h = static_cast<int>(cap_->get(cv::CAP_PROP_FRAME_HEIGHT));
  if (w != p_.width || h != p_.height) {
    err = p_.device + " cannot do " + std::to_string(p_.width) + "x" + std::to_string(p_.height) + " (gives " +
          std::to_string(w) + "x" + std::to_string(h) + ")";
    cap_->release();
    return false;
  }
  health_.set(hal::HealthState::kOk);
  return true;
}

void V4l2ColourCamera::configure() {
  std::string err;
  if (!open(err)) {
    health_.set(hal::HealthState::kFailed, err);
    throw std::runtime_error("v4l2 camera: " + err);
  }
}

void V4l2ColourCamera::start() {}
void V4l2ColourCamera::stop() { cap_->release(); }

void V4l2ColourCamera::lost(const std::string& why) {
  ++errors_;
  cap_->release();
  backoff_s_ = backoff_s_ <= 0 ? 0.1 : std::min(backoff_s_ * 2, p_.reconnect_max_s);
  next_try_ = hal::Clock::now() + hal::from_seconds(backoff_s_);
  health_.set(hal::HealthState::kFailed, why + "; retrying");
}

hal::ReadStatus V4l2ColourCamera::read(hal::ColourImage& out, hal::Duration timeout) {
  if (!cap_->isOpened()) {
    const auto now = hal::Clock::now();
    if (now < next_try_) {
      std::this_thread::sleep_until(std::min(now + timeout, next_try_));
      return hal::ReadStatus::kTimeout;
    }
    std::string err;
    ++reconnects_;
    if (!open(err)) {
      lost(err);
      return hal::ReadStatus::kError;
    }
    backoff_s_ = 0;
  }
  // VideoCapture::read blocks until the next frame (select() inside, ~10 s timeout in
  // OpenCV's V4L2 backend); a device that disappears makes it fail.
  cv::Mat frame;
  if (!cap_->grab()) {
    lost("no frame from " + p_.device + " (device gone?)");
    return hal::ReadStatus::kError;
  }
  const hal::Time host_now = hal::Clock::now();
  if (!cap_->retrieve(frame) || frame.empty() || frame.type() != CV_8UC3) {
    ++errors_;
    health_.set(hal::HealthState::kDegraded, "bad frame from " + p_.device);
    return hal::ReadStatus::kError;
  }
  // Buffer timestamp (ms, the kernel's monotonic clock); fall back to the host clock.
  const double ts_ms = cap_->get(cv::CAP_PROP_POS_MSEC);
  hal::Time stamp = host_now;
  if (ts_ms > 0) {
    const hal::Time t(std::chrono::duration_cast<hal::Duration>(std::chrono::duration<double, std::milli>(ts_ms)));
    if (t <= host_now && host_now - t < std::chrono::seconds(1)) stamp = t;
  }
  out.header.stamp = stamp;
  out.header.frame_id = p_.frame_id;
  out.header.seq = seq_++;
  out.intrinsics = intrinsics_;
  out.bgr.assign(frame.data, frame.data + frame.total() * 3);
  ++samples_;
  health_.set(hal::HealthState::kOk);
  return hal::ReadStatus::kOk;
}

}  // namespace att::drivers::camera
