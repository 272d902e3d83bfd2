#pragma once
// Replay drivers: feed one topic of a ROS 1 bag (rosbag.hpp) as a hal::LaserScanner or
// hal::OdometrySource, paced by the recorded stamps or as fast as possible; read()
// returns kEnd after the last message.
//
// Config keys (the device's map under `devices:`; `driver: replay` already consumed):
//   bag:   path to the .bag file (required)
//   topic: topic to replay (default: the only topic of the right type; an error if the
//          bag has several)
//   rate:  replay speed, 1 = real time, 2 = twice as fast, 0 = as fast as possible
//   time:  "now" (default) or "recorded" -- the time map below
//
// Time map. The sample stamp comes from the message's header stamp (the record time if
// the header stamp is zero). With time: recorded, a stamp of S ns since the Unix epoch
// becomes hal::Time(S ns) -- the same numbers on the hal clock, so stamps from one bag
// keep their differences and order across topics (this is what attention-eval uses).
// With time: now, the bag's origin (the earliest header stamp over all replayable
// topics of the bag) is mapped to the steady-clock instant when the first replay driver
// of that bag file started in this process, and differences are divided by rate:
//   stamp = anchor_now + (S - origin) / rate.
// Several drivers replaying the same bag (low laser, odometry) share that anchor, so
// their samples stay mutually consistent and comparable with hal::Clock::now().
// rate 0 implies time: recorded.
// Pacing: a message is released when hal::Clock::now() >= anchor_now + (S - origin)/rate.
//
// Thread-safety: configure/start/stop from one thread, read() from the driver thread,
// health()/counters() from any thread. stop() wakes a blocked read() at once.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>

#include "config/src/reader.hpp"
#include "drivers/replay/rosbag.hpp"
#include "hal/device.hpp"

namespace att::drivers::replay {

enum class TimeMap { kNow, kRecorded };

struct ReplayOptions {
  std::string bag_path;
  std::string topic;  ///< "" = the only topic of the driver's message type
  double rate = 1.0;  ///< 0 = as fast as possible
  TimeMap time = TimeMap::kNow;
};

/// Reads the keys above from a device map.
ReplayOptions read_replay_options(config::Reader& r);

/// Earliest header stamp (record time if zero) of the first message of every
/// LaserScan/Odometry topic: the bag's origin for TimeMap::kNow.
RosTime bag_stamp_origin(BagReader& bag);

class BagTopicReplay;  // shared implementation

class ReplayLaserScanner final : public hal::LaserScanner {
 public:
  explicit ReplayLaserScanner(ReplayOptions o);
  ~ReplayLaserScanner() override;
  void configure() override;  ///< opens the bag; throws std::runtime_error (file, offset, topic)
  void start() override;
  void stop() override;
  hal::Health health() const override;
  hal::DriverCounters counters() const override;
  std::string driver_name() const override { return "replay"; }
  hal::ReadStatus read(hal::LaserScan& out, hal::Duration timeout) override;

 private:
  std::unique_ptr<BagTopicReplay> impl_;
};

class ReplayOdometry final : public hal::OdometrySource {
 public:
  explicit ReplayOdometry(ReplayOptions o);
  ~ReplayOdometry() override;
  void configure() override;
  void start() override;
  void stop() override;
  hal::Health health() const override;
  hal::DriverCounters counters() const override;
  std::string driver_name() const override { return "replay"; }
  hal::ReadStatus read(hal::Odometry& out, hal::Duration timeout) override;

 private:
  std::unique_ptr<BagTopicReplay> impl_;
};

/// Factories for the daemon's registry (`driver: replay`). They read the keys above and
/// call configure() so that a bad bag fails at start-up with a clear message.
std::unique_ptr<hal::LaserScanner> make_replay_laser_scanner(config::Reader& r);
std::unique_ptr<hal::OdometrySource> make_replay_odometry(config::Reader& r);

}  // namespace att::drivers::replay
