#pragma once
// `driver: mcap`: every device class replays one topic of an MCAP file (mcap_source.hpp),
// paced in real time (or `rate` times faster). Config keys of the device's map:
//   file:  the .mcap file (required)
//   topic: the topic to replay (default: the role's topic in our recordings, e.g. /scan_low)
//   rate:  replay speed, > 0 (1 = real time)
// Devices replaying the same file share one reader thread (a McapPlayer per file and rate
// in the process): it reads the file once, in file order, and releases each message at
// anchor + (stamp - origin) / rate, where origin is the first message's stamp and anchor
// the steady-clock time when the first of those devices started; the sample is stamped
// with that release time, so stamps stay comparable with hal::Clock::now() and keep
// their recorded differences across topics. Each device has a queue of 8 samples; a
// device that falls behind loses the oldest (counted as errors). After the last message
// read() returns kEnd; a corrupt file fails the devices with the reader's reason (health).
// The joints replay their recorded states and ignore commands.
#include <memory>

#include "config/src/reader.hpp"
#include "hal/device.hpp"

namespace att::drivers::replay {

std::unique_ptr<hal::LaserScanner> make_mcap_laser(config::Reader& r, const std::string& role);
std::unique_ptr<hal::TofCamera> make_mcap_tof(config::Reader& r, const std::string& role);
std::unique_ptr<hal::ColourCamera> make_mcap_colour(config::Reader& r, const std::string& role);
std::unique_ptr<hal::OdometrySource> make_mcap_odometry(config::Reader& r, const std::string& role);
std::unique_ptr<hal::JointBus> make_mcap_joints(config::Reader& r, const std::string& role);

}  // namespace att::drivers::replay
