#include "drivers/tof/openni2_tof.hpp"

#include <OpenNI.h>

#include <cmath>
#include <stdexcept>
#include <thread>

namespace att::drivers::tof {

struct OpenNi2Tof::Impl {
  openni::Device device;
  openni::VideoStream depth, ir;
  bool open = false, has_ir = false;
  openni::VideoFrameRef depth_frame, ir_frame;
  void close() {
    if (has_ir) {
      ir.stop();
      ir.destroy();
    }
    depth.stop();
    depth.destroy();
    if (device.isValid()) device.close();
    open = has_ir = false;
  }
};

namespace {
std::string oni_error(const std::string& what) { return what + ": " + openni::OpenNI::getExtendedError(); }
}  // namespace

OpenNi2Tof::OpenNi2Tof(OpenNi2Params p) : p_(std::move(p)), impl_(std::make_unique<Impl>()) {
  health_.set(hal::HealthState::kFailed, "not opened");
}

OpenNi2Tof::~OpenNi2Tof() {
  impl_->close();
}

bool OpenNi2Tof::open(std::string& err) {
  impl_->close();
  if (openni::OpenNI::initialize() != openni::STATUS_OK) {
    err = oni_error("OpenNI2 initialisation failed");
    return false;
  }
  const char* uri = p_.uri.empty() ? openni::ANY_DEVICE : p_.uri.c_str();
  if (impl_->device.open(uri) != openni::STATUS_OK) {
    err = oni_error(p_.uri.empty() ? "no OpenNI2 device found" : "cannot open " + p_.uri);
    return false;
  }
  if (impl_->depth.create(impl_->device, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
    err = oni_error("device has no depth stream");
    impl_->device.close();
    return false;
  }
  const openni::VideoMode current = impl_->depth.getVideoMode();
  const bool wanted = current.getResolutionX() == p_.width && current.getResolutionY() == p_.height &&
                      current.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_1_MM;
  if (!wanted) {
    openni::VideoMode mode = current;
    mode.setResolution(p_.width, p_.height);
    mode.setFps(static_cast<int>(p_.rate_hz));
    mode.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
    // recordings (.oni) and some devices cannot change mode: keep theirs if it is in mm
    if (impl_->depth.setVideoMode(mode) != openni::STATUS_OK &&
        current.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_1_MM) {
      err = oni_error("depth mode " + std::to_string(p_.width) + "x" + std::to_string(p_.height) + " in mm not supported");
      impl_->close();
      return false;
    }
  }
  if (p_.amplitude && impl_->device.hasSensor(openni::SENSOR_IR) &&
      impl_->ir.create(impl_->device, openni::SENSOR_IR) == openni::STATUS_OK) {
    impl_->has_ir = impl_->ir.start() == openni::STATUS_OK;
  }
  if (impl_->depth.start() != openni::STATUS_OK) {
    err = oni_error("cannot start the depth stream");
    impl_->close();
    return false;
  }
  impl_->open = true;
  health_.set(impl_->has_ir || !p_.amplitude ? hal::HealthState::kOk : hal::HealthState::kDegraded,
              impl_->has_ir || !p_.amplitude ? "" : "no IR stream: amplitude is empty");
  return true;
}

void OpenNi2Tof::configure() {
  std::string err;
  if (!open(err)) {
    health_.set(hal::HealthState::kFailed, err);
    throw std::runtime_error("openni2 ToF: " + err);
  }
}

void OpenNi2Tof::start() {}
void OpenNi2Tof::stop() { impl_->close(); }

void OpenNi2Tof::lost(const std::string& why) {
  ++errors_;
  impl_->close();
  backoff_s_ = backoff_s_ <= 0 ? 0.2 : std::min(backoff_s_ * 2, p_.reconnect_max_s);
  next_try_ = hal::Clock::now() + hal::from_seconds(backoff_s_);
  health_.set(hal::HealthState::kFailed, why + "; retrying");
}

hal::ReadStatus OpenNi2Tof::read(hal::TofFrame& out, hal::Duration timeout) {
  if (!impl_->open) {
    const auto now = hal::Clock::now();
    if (now < next_try_) {
      std::this_thread::sleep_until(std::min(now + timeout, next_try_));
      return hal::ReadStatus::kTimeout;
    }
    ++reconnects_;
    std::string err;
    if (!open(err)) {
      lost(err);
      return hal::ReadStatus::kError;
    }
    backoff_s_ = 0;
  }
  openni::VideoStream* streams[] = {&impl_->depth};
  int ready = -1;
  const int ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count());
  const openni::Status st = openni::OpenNI::waitForAnyStream(streams, 1, &ready, ms);
  if (st == openni::STATUS_TIME_OUT) return hal::ReadStatus::kTimeout;
  if (st != openni::STATUS_OK || impl_->depth.readFrame(&impl_->depth_frame) != openni::STATUS_OK) {
    lost(oni_error("depth stream failed"));
    return hal::ReadStatus::kError;
  }
  const hal::Time rx = hal::Clock::now();
  const auto& f = impl_->depth_frame;
  const int w = f.getWidth(), h = f.getHeight();
  out.intrinsics.width = w;
  out.intrinsics.height = h;
  // some devices (and OpenNI2's Dummy device) report no field of view: use the configured one
  double hfov = impl_->depth.getHorizontalFieldOfView(), vfov = impl_->depth.getVerticalFieldOfView();
  if (!(hfov > 0.01)) hfov = p_.hfov_deg * M_PI / 180.0;
  if (!(vfov > 0.01)) vfov = 2.0 * std::atan(std::tan(hfov / 2.0) * h / w);
  out.intrinsics.fx = (w / 2.0) / std::tan(hfov / 2.0);
  out.intrinsics.fy = (h / 2.0) / std::tan(vfov / 2.0);
  out.intrinsics.cx = (w - 1) / 2.0;
  out.intrinsics.cy = (h - 1) / 2.0;
  out.depth_m.resize(static_cast<std::size_t>(w) * h);
  const auto* px = static_cast<const openni::DepthPixel*>(f.getData());
  const int stride = f.getStrideInBytes() / static_cast<int>(sizeof(openni::DepthPixel));
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) out.depth_m[static_cast<std::size_t>(v) * w + u] = px[v * stride + u] / 1000.f;
  out.amplitude.assign(out.depth_m.size(), 0.f);
  if (impl_->has_ir && impl_->ir.readFrame(&impl_->ir_frame) == openni::STATUS_OK &&
      impl_->ir_frame.getWidth() == w && impl_->ir_frame.getHeight() == h) {
    const auto* ir = static_cast<const openni::Grayscale16Pixel*>(impl_->ir_frame.getData());
    const int irs = impl_->ir_frame.getStrideInBytes() / 2;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) out.amplitude[static_cast<std::size_t>(v) * w + u] = ir[v * irs + u];
    out.amplitude_max = 1023.f;
  }
  // device clock (us) -> host monotonic clock: a frame cannot arrive before it was taken
  const double dev_us = static_cast<double>(f.getTimestamp());
  const double rx_us = std::chrono::duration<double, std::micro>(rx.time_since_epoch()).count();
  const double d = rx_us - dev_us;
  if (!have_offset_ || d < offset_us_) offset_us_ = d;
  else offset_us_ += 0.002 * (d - offset_us_);
  have_offset_ = true;
  out.header.stamp = hal::Time(std::chrono::duration_cast<hal::Duration>(std::chrono::duration<double, std::micro>(dev_us + offset_us_)));
  out.header.frame_id = p_.frame_id;
  out.header.seq = seq_++;
  ++samples_;
  return hal::ReadStatus::kOk;
}

}  // namespace att::drivers::tof
