#pragma once
// MCAP recording of what the daemon sees and concludes (issue 19, docs/recording.md).
//
// Recording: one MCAP file (drivers/mcap), written on the caller's thread: profile ros2,
// every sensor sample as its ROS 2 message (schema encoding ros2msg, message encoding
// cdr, drivers/ros2msg/convert.hpp), the tracks and events as JSON (schema encoding
// jsonschema), the config used as a Metadata record "attentiond.config", and at close
// the rosbag2 Metadata record ("rosbag2" / serialized_bag_info); the sink adds the
// daemon's `status` as diagnostic_msgs/DiagnosticArray on /diagnostics once a second. Channels are made when
// their first message comes; each carries rosbag2's offered_qos_profiles.
// A write that fails (a full disk, an I/O error) or a file that reaches max_file_mb
// ends the recording: from then on every message is counted as lost, never written;
// what was flushed before stays readable (the MCAP reader reads a file cut short).
//
// RecordSink: the output stream's sink "record" (daemon/sinks/sink.hpp) that owns one
// Recording at a time on its thread; started by --record FILE / record.path, or by the
// socket ops record_start / record_stop (docs/protocol.md). It consumes every sample
// topic at full rate; what its queues cannot hold (a slow disk) is dropped by the port
// and counted there (status.sinks[].topics), a failed write is a `driver_fault` event
// with device "record" and status.sinks[].state.state "failed".
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/people/track.hpp"
#include "daemon/events.hpp"
#include "daemon/output.hpp"
#include "daemon/sinks/record_params.hpp"
#include "hal/types.hpp"

namespace att::mcap {
class Writer;
}

namespace att::daemon {

struct Settings;

/// What a recording says about the run it comes from (the "attentiond.config" metadata).
struct RecordingInfo {
  std::string config_file;
  std::string config_yaml;   ///< the config as loaded (YAML text)
  std::string run_id, mode;  ///< mode: "fake", "config", "replay", "lockstep"
  nlohmann::json targets = nlohmann::json::array();  ///< [{name, position_m}] in use
  hal::Time origin{};        ///< t = 0 of the event times
};
RecordingInfo recording_info(const Settings& s);

/// Channels of a recording, in this order (topic names: channel_topic()).
enum class RecChannel : std::uint8_t {
  kScanLow, kScanHigh, kTof, kColour, kOdometry, kJoints, kTracks, kEvents, kDiagnostics, kCount
};
inline constexpr std::size_t kRecChannels = static_cast<std::size_t>(RecChannel::kCount);
const char* channel_topic(RecChannel c);

class Recording {
 public:
  /// Creates path and writes the header and the config metadata. Throws mcap::Error.
  Recording(const std::string& path, const RecordParams& p, RecordingInfo info);
  ~Recording();
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;

  void scan(bool high, const hal::LaserScan& s);
  void odometry(const hal::Odometry& o);
  void joints(const hal::JointStates& j);
  void tof(const hal::TofFrame& f);
  void colour(const hal::ColourImage& c);
  void tracks(const core::people::Tracks& t);
  void event(const Event& e);
  /// The `status` result (or reply) as diagnostic_msgs/DiagnosticArray (daemon/sinks/diagnostics.hpp).
  void diagnostics(const nlohmann::json& status, hal::Time stamp);
  /// The open chunk to disk now (when flush_s has passed since the last one, unless forced).
  void flush(bool force = false);
  /// rosbag2 metadata, summary, footer. Idempotent; a failure is counted like a write's.
  void close();

  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  const std::string& path() const { return path_; }
  std::uint64_t written() const;
  std::uint64_t lost() const { return lost_; }
  std::uint64_t bytes() const;
  std::uint64_t count(RecChannel c) const { return counts_[static_cast<std::size_t>(c)]; }
  /// {"path", "state": recording|closed|failed, "reason", "messages", "lost", "bytes", "channels": {topic: n}}
  nlohmann::json status() const;

 private:
  void put(RecChannel c, hal::Time stamp, const std::vector<std::uint8_t>& bytes);
  std::uint16_t channel(RecChannel c, const std::string& frame_or_meta = {});
  void fail(const std::string& why);

  std::string path_;
  RecordParams params_;
  RecordingInfo info_;
  std::unique_ptr<mcap::Writer> w_;
  std::array<int, kRecChannels> ids_{};  // channel id + 1, 0 = not made yet
  std::array<std::uint64_t, kRecChannels> counts_{};
  std::map<std::string, std::uint16_t> schemas_;
  std::uint64_t lost_ = 0;
  std::uint64_t first_ns_ = 0, last_ns_ = 0;
  hal::Time last_stamp_{};
  hal::Time last_flush_{};
  std::string error_;
  bool closed_ = false;
  std::vector<std::uint8_t> buf_;
  struct Msgs;  // reused ROS 2 message structs (no allocation per sample once warm)
  std::unique_ptr<Msgs> m_;
};

/// --replay FILE: every device role whose topic (replay.topics) the file has replays it
/// (`driver: mcap`, drivers/replay/mcap_driver.hpp), every other role is none; the
/// recording's targets are used when the config names none. Throws for a file that
/// cannot be read or has none of the topics.
void use_replay(Settings& s, const std::string& file);

class Sink;
struct Options;
/// The record sink when record.enabled, record.path or --record turn it on; else null.
std::unique_ptr<Sink> make_record_sink(const Settings& s, const Options& o);

}  // namespace att::daemon
