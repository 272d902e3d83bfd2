#include "daemon/sinks/record.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>

#include "daemon/daemon.hpp"
#include "daemon/server.hpp"
#include "daemon/settings.hpp"
#include "daemon/sinks/diagnostics.hpp"
#include "daemon/sinks/sink.hpp"
#include "drivers/mcap/mcap.hpp"
#include "drivers/ros2msg/convert.hpp"

namespace att::daemon {

// --------------------------------------------------------------- recording ----

namespace {

struct ChannelSpec {
  const char* topic;
  const char* type;  // ros2 type or JSON schema title
};
constexpr std::array<ChannelSpec, kRecChannels> kSpecs{{
    {"/scan_low", "sensor_msgs/msg/LaserScan"},
    {"/scan_high", "sensor_msgs/msg/LaserScan"},
    {"/tof/points", "sensor_msgs/msg/PointCloud2"},
    {"/camera/image_raw", "sensor_msgs/msg/Image"},
    {"/odom", "nav_msgs/msg/Odometry"},
    {"/joint_states", "sensor_msgs/msg/JointState"},
    {"/attentiond/tracks", "attentiond/Tracks"},
    {"/attentiond/events", "attentiond/Event"},
    {"/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"},
}};

bool is_json(std::size_t i) {
  return i == static_cast<std::size_t>(RecChannel::kTracks) || i == static_cast<std::size_t>(RecChannel::kEvents);
}
bool is_reliable(std::size_t i) { return i >= static_cast<std::size_t>(RecChannel::kTracks); }

// rosbag2 (Humble) QoS as `ros2 bag record` stores it: sensor data best effort, volatile;
// tracks, events reliable. Durations "infinite" as rmw writes them.
std::string qos_yaml(bool reliable) {
  const char* inf = "\n    sec: 9223372036\n    nsec: 854775807";
  return std::string("- history: 1\n  depth: ") + (reliable ? "10" : "5") + "\n  reliability: " +
         (reliable ? "1" : "2") + "\n  durability: 2\n  deadline:" + inf + "\n  lifespan:" + inf +
         "\n  liveliness: 1\n  liveliness_lease_duration:" + inf + "\n  avoid_ros_namespace_conventions: false\n";
}

const char* kTracksSchema = R"js({"title":"attentiond/Tracks","description":"the tracker's tracks after an update (odom frame)",
"type":"object","properties":{"t":{"type":"number","description":"s since the run's origin"},
"tracks":{"type":"array","items":{"type":"object","properties":{"id":{"type":"integer"},
"state":{"type":"string","enum":["candidate","verified"]},"position_m":{"type":"array","items":{"type":"number"}},
"velocity_m_s":{"type":"array","items":{"type":"number"}},"detection_rate":{"type":"number"},
"times_viewed":{"type":"integer"},"verifications":{"type":"integer"}}}}}})js";
const char* kEventSchema = R"js({"title":"attentiond/Event","description":"a perception or health event as the command socket sends it (docs/protocol.md)",
"type":"object","properties":{"event":{"type":"string"},"seq":{"type":"integer"},"t":{"type":"number"}},
"required":["event","seq","t"]})js";

uint64_t ns_of(hal::Time t) {
  const auto n = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  return n > 0 ? static_cast<uint64_t>(n) : 0;
}

std::string intrinsics_text(const hal::Intrinsics& k) {
  char b[256];
  std::snprintf(b, sizeof b, "%d %d %.17g %.17g %.17g %.17g %.17g %.17g", k.width, k.height, k.fx, k.fy, k.cx, k.cy,
                k.k1, k.k2);
  return b;
}

}  // namespace

const char* channel_topic(RecChannel c) { return kSpecs[static_cast<std::size_t>(c)].topic; }

struct Recording::Msgs {
  ros2msg::LaserScan scan;
  ros2msg::Odometry odom;
  ros2msg::JointState joints;
  ros2msg::PointCloud2 cloud;
  ros2msg::Image image;
};

RecordingInfo recording_info(const Settings& s) {
  RecordingInfo i;
  i.config_file = s.file;
  YAML::Emitter e;
  e << s.doc;
  i.config_yaml = e.c_str();
  for (const auto& t : s.targets)
    i.targets.push_back({{"name", t.name}, {"position_m", {t.position_m.x(), t.position_m.y(), t.position_m.z()}}});
  return i;
}

Recording::Recording(const std::string& path, const RecordParams& p, RecordingInfo info)
    : path_(path), params_(p), info_(std::move(info)), m_(std::make_unique<Msgs>()) {
  mcap::WriterOptions o;
  o.compression = p.compression == "none" ? "" : p.compression;
  o.chunk_size = static_cast<uint64_t>(p.chunk_kb) * 1024;
  o.zstd_level = p.zstd_level;
  o.chunk_crc = p.chunk_crc;
  w_ = std::make_unique<mcap::Writer>(path, o);
  mcap::Metadata m{"attentiond.config",
                   {{"config_file", info_.config_file},
                    {"config_yaml", info_.config_yaml},
                    {"run_id", info_.run_id},
                    {"mode", info_.mode},
                    {"targets", info_.targets.dump()},
                    {"origin_ns", std::to_string(ns_of(info_.origin))},
                    {"version", ATT_VERSION}}};
  w_->write_metadata(m);
  w_->flush();  // a file that cannot be written fails here, at the start
  last_flush_ = hal::Clock::now();
}

Recording::~Recording() {
  try {
    close();
  } catch (...) {
  }
}

std::uint64_t Recording::written() const {
  std::uint64_t n = 0;
  for (auto c : counts_) n += c;
  return n;
}

std::uint64_t Recording::bytes() const { return w_ ? w_->bytes_written() : 0; }

void Recording::fail(const std::string& why) {
  if (!error_.empty()) return;
  error_ = why;
  spdlog::error("record: {}: {}; recording stopped, every further message is counted as lost", path_, why);
}

std::uint16_t Recording::channel(RecChannel c, const std::string& meta) {
  const auto i = static_cast<std::size_t>(c);
  if (ids_[i]) return static_cast<std::uint16_t>(ids_[i] - 1);
  const ChannelSpec& s = kSpecs[i];
  const bool json = is_json(i);
  auto it = schemas_.find(s.type);
  std::uint16_t sid = 0;
  if (it != schemas_.end()) {
    sid = it->second;
  } else {
    sid = json ? w_->add_schema(s.type, "jsonschema", std::string_view(c == RecChannel::kTracks ? kTracksSchema : kEventSchema))
               : w_->add_schema(s.type, "ros2msg", ros2msg::schema_text(s.type));
    schemas_[s.type] = sid;
  }
  mcap::KeyValues md{{"offered_qos_profiles", qos_yaml(is_reliable(i))}};
  if (!meta.empty()) md["attentiond.intrinsics"] = meta;
  const std::uint16_t id = w_->add_channel(sid, s.topic, json ? "json" : "cdr", md);
  ids_[i] = id + 1;
  return id;
}

void Recording::put(RecChannel c, hal::Time stamp, const std::vector<std::uint8_t>& bytes) {
  if (failed() || closed_) {
    ++lost_;
    return;
  }
  if (params_.max_file_mb > 0 && static_cast<double>(w_->bytes_written()) > params_.max_file_mb * 1e6) {
    char mb[32];
    std::snprintf(mb, sizeof mb, "%g", params_.max_file_mb);
    fail(std::string("the file reached record.max_file_mb = ") + mb + " MB");
    ++lost_;
    return;
  }
  try {
    const std::uint16_t id = channel(c);
    const uint64_t t = ns_of(stamp);
    const auto i = static_cast<std::size_t>(c);
    w_->write(id, t, t, bytes, static_cast<uint32_t>(counts_[i]));
    ++counts_[i];
    if (first_ns_ == 0 || t < first_ns_) first_ns_ = t;
    if (t > last_ns_) last_ns_ = t;
    if (stamp > last_stamp_) last_stamp_ = stamp;
  } catch (const std::exception& e) {
    fail(e.what());
    ++lost_;
  }
}

void Recording::scan(bool high, const hal::LaserScan& s) {
  ros2msg::to_ros(s, m_->scan);
  ros2msg::encode(m_->scan, buf_);
  put(high ? RecChannel::kScanHigh : RecChannel::kScanLow, s.header.stamp, buf_);
}

void Recording::odometry(const hal::Odometry& o) {
  ros2msg::to_ros(o, m_->odom, {"odom", "base_link"});
  ros2msg::encode(m_->odom, buf_);
  put(RecChannel::kOdometry, o.header.stamp, buf_);
}

void Recording::joints(const hal::JointStates& j) {
  ros2msg::to_ros(j, m_->joints);
  ros2msg::encode(m_->joints, buf_);
  put(RecChannel::kJoints, j.header.stamp, buf_);
}

void Recording::tof(const hal::TofFrame& f) {
  if (!ids_[static_cast<std::size_t>(RecChannel::kTof)] && !failed()) {
    try {
      channel(RecChannel::kTof, intrinsics_text(f.intrinsics) + " " + std::to_string(f.amplitude_max));
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
  ros2msg::to_ros(f, m_->cloud);
  ros2msg::encode(m_->cloud, buf_);
  put(RecChannel::kTof, f.header.stamp, buf_);
}

void Recording::colour(const hal::ColourImage& c) {
  if (!ids_[static_cast<std::size_t>(RecChannel::kColour)] && !failed()) {
    try {
      channel(RecChannel::kColour, intrinsics_text(c.intrinsics));
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
  try {
    ros2msg::to_ros(c, m_->image);
  } catch (const ros2msg::ConvertError& e) {
    ++lost_;  // a malformed sample from a driver: not recorded, counted
    return;
  }
  ros2msg::encode(m_->image, buf_);
  put(RecChannel::kColour, c.header.stamp, buf_);
}

void Recording::tracks(const core::people::Tracks& t) {
  hal::Time stamp = last_stamp_;
  for (const auto& x : t) stamp = std::max(stamp, x.stamp);
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& x : t) {
    arr.push_back({{"id", x.id},
                   {"state", core::people::to_string(x.state)},
                   {"position_m", {x.position_odom_m.x(), x.position_odom_m.y()}},
                   {"velocity_m_s", {x.velocity_odom_m_s.x(), x.velocity_odom_m_s.y()}},
                   {"detection_rate", x.detection_rate},
                   {"times_viewed", x.times_viewed},
                   {"verifications", x.verifications}});
  }
  const std::string s = nlohmann::json{{"t", hal::to_seconds(stamp - info_.origin)}, {"tracks", arr}}.dump();
  buf_.assign(s.begin(), s.end());
  put(RecChannel::kTracks, stamp, buf_);
}

void Recording::event(const Event& e) {
  const std::string s = to_json(e, info_.origin).dump();
  buf_.assign(s.begin(), s.end());
  put(RecChannel::kEvents, e.stamp, buf_);
}

void Recording::diagnostics(const nlohmann::json& status, hal::Time stamp) {
  encode_diagnostics(status, ns_of(stamp), buf_);
  put(RecChannel::kDiagnostics, stamp, buf_);
}

void Recording::flush(bool force) {
  if (failed() || closed_) return;
  const hal::Time now = hal::Clock::now();
  if (!force && hal::to_seconds(now - last_flush_) < params_.flush_s) return;
  last_flush_ = now;
  try {
    w_->flush();
  } catch (const std::exception& e) {
    fail(e.what());
  }
}

void Recording::close() {
  if (closed_ || !w_) return;
  closed_ = true;
  if (failed()) return;  // the writer is unusable; what was flushed stays readable
  try {
    // rosbag2's own record of the bag (what `ros2 bag info` prints)
    std::string y = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n";
    y += "  duration:\n    nanoseconds: " + std::to_string(last_ns_ - first_ns_) + "\n";
    y += "  starting_time:\n    nanoseconds_since_epoch: " + std::to_string(first_ns_) + "\n";
    y += "  message_count: " + std::to_string(written()) + "\n  topics_with_message_count:\n";
    for (std::size_t i = 0; i < kRecChannels; ++i) {
      if (!ids_[i]) continue;
      const bool json = is_json(i);
      const std::string qos = qos_yaml(is_reliable(i));
      std::string esc;  // the QoS YAML as one double-quoted scalar
      for (char ch : qos) esc += ch == '\n' ? std::string("\\n") : std::string(1, ch);
      y += "    - topic_metadata:\n        name: " + std::string(kSpecs[i].topic) + "\n        type: " +
           kSpecs[i].type + "\n        serialization_format: " + (json ? "json" : "cdr") +
           "\n        offered_qos_profiles: \"" + esc + "\"\n      message_count: " + std::to_string(counts_[i]) + "\n";
    }
    const std::string file = path_.substr(path_.find_last_of('/') + 1);
    y += "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - " + file + "\n";
    // version 5 has the per-file list (rosbag2's metadata reader requires it)
    y += "  files:\n    - path: " + file + "\n      starting_time:\n        nanoseconds_since_epoch: " +
         std::to_string(first_ns_) + "\n      duration:\n        nanoseconds: " + std::to_string(last_ns_ - first_ns_) +
         "\n      message_count: " + std::to_string(written()) + "\n";
    // rosbag2's own record (Iron and later write and read ROS_DISTRO in it; the schemas are Humble's)
    w_->write_metadata({"rosbag2", {{"ROS_DISTRO", "humble"}, {"serialized_bag_info", y}}});
    w_->close();
  } catch (const std::exception& e) {
    fail(e.what());
  }
}

nlohmann::json Recording::status() const {
  nlohmann::json ch = nlohmann::json::object();
  for (std::size_t i = 0; i < kRecChannels; ++i)
    if (ids_[i]) ch[kSpecs[i].topic] = counts_[i];
  return {{"path", path_},
          {"state", failed() ? "failed" : closed_ ? "closed" : "recording"},
          {"reason", error_},
          {"messages", written()},
          {"lost", lost_},
          {"bytes", bytes()},
          {"channels", ch}};
}

}  // namespace att::daemon
