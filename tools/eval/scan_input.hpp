#pragma once
// track-bag's input (tools/eval/tracking.cpp): the scans of one sensor_msgs/LaserScan
// topic and, optionally, the messages of one nav_msgs/Odometry topic, in file order,
// from a ROS 1 bag (v2.0, drivers/replay/rosbag.hpp) or an MCAP file (attentiond's
// recordings and rosbag2 MCAP files, drivers/replay/mcap_source.hpp), told apart by the
// file's first bytes (the MCAP magic).
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "hal/types.hpp"

namespace att::eval {

class ScanInput {
 public:
  /// Opens the file and checks the topics' types; throws std::runtime_error naming the
  /// file, the topic and the LaserScan topics the file has.
  ScanInput(const std::string& path, const std::string& scan_topic, const std::string& odom_topic);
  ~ScanInput();
  ScanInput(const ScanInput&) = delete;
  ScanInput& operator=(const ScanInput&) = delete;

  bool is_mcap() const { return mcap_; }
  const char* format() const { return mcap_ ? "MCAP" : "ROS 1 bag"; }
  /// Messages on the scan topic and on both topics (MCAP: from the summary's statistics,
  /// 0 for a file without one).
  std::size_t scan_count() const { return scan_count_; }
  /// false for an MCAP file without a summary (cut short): the counts are unknown (0).
  bool has_counts() const { return !mcap_ || summary_; }
  std::size_t message_count() const { return message_count_; }

  /// Calls on_odom / on_scan for each message of the two topics in file order. The scan's
  /// header.stamp is its header stamp on the hal clock (ns since the epoch), stamp_s the
  /// same in seconds. An MCAP file cut short ends the scan (a warning on stderr);
  /// messages that do not decode are skipped and counted (skipped()).
  void run(const std::function<void(const hal::LaserScan&, double stamp_s)>& on_scan,
           const std::function<void(const hal::Odometry&)>& on_odom);
  std::size_t skipped() const { return skipped_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool mcap_ = false, summary_ = false;
  std::size_t scan_count_ = 0, message_count_ = 0, skipped_ = 0;
};

/// The file starts with the MCAP magic (0x89 "MCAP0\r\n").
bool is_mcap_file(const std::string& path);

}  // namespace att::eval
