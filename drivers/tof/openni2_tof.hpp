#pragma once
// Depth cameras through OpenNI2 (Debian's libopenni2): PrimeSense/Asus Xtion,
// Orbbec Astra (with Orbbec's OpenNI2 driver), Kinect v2 — a real ToF sensor — with
// libfreenect2's OpenNI2 driver, and recorded .oni files (uri = path to the file).
// Gives depth in metres (from PIXEL_FORMAT_DEPTH_1_MM), the IR stream as amplitude,
// intrinsics from the stream's fields of view, and timestamps from the device clock (us)
// mapped onto the host's monotonic clock (lower envelope of host_rx - device_ts).
// Reconnects with back-off when the device disappears.
#include <atomic>
#include <memory>
#include <string>

#include "hal/device.hpp"

namespace att::drivers::tof {

struct OpenNi2Params {
  std::string uri;  ///< "" = any device; else a device URI or an .oni file
  int width = 640, height = 480;
  double rate_hz = 30.0;
  bool amplitude = true;  ///< open the IR stream too
  double hfov_deg = 58.0;  ///< used when the device reports no field of view
  std::string frame_id = "tof_camera";
  double reconnect_max_s = 5.0;
};

class OpenNi2Tof final : public hal::TofCamera {
 public:
  explicit OpenNi2Tof(OpenNi2Params p);
  ~OpenNi2Tof() override;
  void configure() override;  ///< throws with OpenNI2's reason if no device opens
  void start() override;
  void stop() override;
  hal::ReadStatus read(hal::TofFrame& out, hal::Duration timeout) override;
  hal::Health health() const override { return health_.get(); }
  hal::DriverCounters counters() const override { return {samples_, errors_, reconnects_}; }
  std::string driver_name() const override { return "openni2"; }

 private:
  struct Impl;
  bool open(std::string& err);
  void lost(const std::string& why);

  OpenNi2Params p_;
  std::unique_ptr<Impl> impl_;
  hal::HealthCell health_;
  std::atomic<std::uint64_t> samples_{0}, errors_{0}, reconnects_{0};
  hal::Time next_try_{};
  double backoff_s_ = 0;
  std::uint64_t seq_ = 0;
  double offset_us_ = 0;
  bool have_offset_ = false;
};

}  // namespace att::drivers::tof
