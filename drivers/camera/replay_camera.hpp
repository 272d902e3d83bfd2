#pragma once
// Replay drivers for recorded colour and depth streams, so the daemon and the
// evaluation tools can run on recordings.
//
// A recording is a folder. Colour: *.png / *.jpg frames. Depth: *.pcd organised clouds
// (see pcd_frame.hpp), or pairs depth_NNNN.png (16-bit, millimetres) + amplitude_NNNN.png
// (8 or 16 bit) with the intrinsics given in the params. Frames are played in file-name
// order; an optional stamps.csv ("file,stamp_s" lines) gives their times, else they are
// paced at rate_hz. At the end: kEnd, or start over with loop: true.
#include <atomic>
#include <string>
#include <vector>

#include "hal/device.hpp"

namespace att::drivers::camera {

struct ReplayParams {
  std::string folder;
  double rate_hz = 30.0;
  bool loop = false;
  bool realtime = true;  ///< pace by the stamps / rate; false = as fast as read() is called
  std::string frame_id = "camera";
  // depth PNG recordings only:
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

/// Files in folder with one of the extensions (lower case, with dot), sorted by name.
std::vector<std::string> list_frames(const std::string& folder, const std::vector<std::string>& extensions,
                                     const std::string& prefix = {});

class ReplayBase {
 protected:
  explicit ReplayBase(ReplayParams p) : p_(std::move(p)) {}
  /// Next index to play, waiting for its time; -1 on timeout, -2 at the end.
  long next_index(std::size_t count, hal::Duration timeout);
  void load_stamps(const std::vector<std::string>& files);

  ReplayParams p_;
  std::vector<double> stamps_s_;
  std::size_t next_ = 0;
  hal::Time t_start_{};
  bool started_ = false;
  std::uint64_t seq_ = 0;
  hal::HealthCell health_;
  std::atomic<std::uint64_t> samples_{0}, errors_{0};
};

class ReplayColourCamera final : public hal::ColourCamera, ReplayBase {
 public:
  explicit ReplayColourCamera(ReplayParams p);
  void configure() override;
  void start() override { started_ = false; }
  void stop() override {}
  hal::ReadStatus read(hal::ColourImage& out, hal::Duration timeout) override;
  hal::Health health() const override { return health_.get(); }
  hal::DriverCounters counters() const override { return {samples_, errors_, 0}; }
  std::string driver_name() const override { return "replay"; }

 private:
  std::vector<std::string> files_;
};

class ReplayTofCamera final : public hal::TofCamera, ReplayBase {
 public:
  explicit ReplayTofCamera(ReplayParams p);
  void configure() override;
  void start() override { started_ = false; }
  void stop() override {}
  hal::ReadStatus read(hal::TofFrame& out, hal::Duration timeout) override;
  hal::Health health() const override { return health_.get(); }
  hal::DriverCounters counters() const override { return {samples_, errors_, 0}; }
  std::string driver_name() const override { return "replay"; }

 private:
  std::vector<std::string> files_;      // .pcd or depth_*.png
  std::vector<std::string> amplitude_;  // matching amplitude_*.png (png recordings)
};

}  // namespace att::drivers::camera
