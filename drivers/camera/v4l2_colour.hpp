#pragma once
// Colour camera through V4L2 (OpenCV VideoCapture with the CAP_V4L2 backend).
// Configured resolution, rate, exposure (auto or a fixed value), BGR output, the
// driver's buffer timestamp (CLOCK_MONOTONIC on uvcvideo) as the acquisition time, and
// reconnection with back-off when the device disappears (USB unplugged) or stops
// delivering frames.
#include <atomic>
#include <memory>
#include <string>

#include "hal/device.hpp"

namespace cv {
class VideoCapture;
}

namespace att::drivers::camera {

struct V4l2Params {
  std::string device = "/dev/video0";
  int width = 640, height = 480;
  double rate_hz = 30.0;
  double exposure = -1.0;  ///< < 0 = auto exposure; else the V4L2 exposure_absolute value (100 us units)
  double hfov_deg = 60.0;  ///< for the intrinsics when no calibration is given
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< calibration (0 = derive from hfov)
  std::string frame_id = "colour_camera";
  double reconnect_max_s = 5.0;
  double stall_timeout_s = 1.0;
};

class V4l2ColourCamera final : public hal::ColourCamera {
 public:
  explicit V4l2ColourCamera(V4l2Params p);
  ~V4l2ColourCamera() override;
  void configure() override;  ///< opens once; throws with the reason if it cannot
  void start() override;
  void stop() override;
  hal::ReadStatus read(hal::ColourImage& out, hal::Duration timeout) override;
  hal::Health health() const override { return health_.get(); }
  hal::DriverCounters counters() const override { return {samples_, errors_, reconnects_}; }
  std::string driver_name() const override { return "v4l2"; }

 private:
  bool open(std::string& err);
  void lost(const std::string& why);

  V4l2Params p_;
  std::unique_ptr<cv::VideoCapture> cap_;
  hal::HealthCell health_;
  std::atomic<std::uint64_t> samples_{0}, errors_{0}, reconnects_{0};
  hal::Time next_try_{};
  double backoff_s_ = 0;
  std::uint64_t seq_ = 0;
  hal::Intrinsics intrinsics_;
};

}  // namespace att::drivers::camera
