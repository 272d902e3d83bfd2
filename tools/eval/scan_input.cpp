#include "tools/eval/scan_input.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <vector>

#include "drivers/mcap/mcap.hpp"
#include "drivers/replay/mcap_source.hpp"
#include "drivers/replay/rosbag.hpp"

namespace att::eval {

namespace replay = drivers::replay;

bool is_mcap_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char m[8] = {};
  if (!f.read(m, sizeof m)) return false;
  return std::memcmp(m, "\x89MCAP0\r\n", 8) == 0;
}

struct ScanInput::Impl {
  std::string path, scan_topic, odom_topic;
  std::optional<replay::BagReader> bag;
  std::optional<replay::McapSource> mcap;
};

namespace {

std::string list_or_none(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& t : v) s += (s.empty() ? "" : ", ") + t;
  return s.empty() ? "none" : s;
}

}  // namespace

ScanInput::ScanInput(const std::string& path, const std::string& scan_topic, const std::string& odom_topic)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.path = path;
  d.scan_topic = scan_topic;
  d.odom_topic = odom_topic;
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("cannot open '" + path + "'");
  }
  mcap_ = is_mcap_file(path);
  if (!mcap_) {
    try {
      d.bag.emplace(path);
    } catch (const replay::BagError& e) {
      throw std::runtime_error(std::string("not MCAP (no MCAP magic) and not a readable ROS 1 bag: ") + e.what());
    }
    replay::BagReader& bag = *d.bag;
    if (!replay::is_laser_scan_type(bag.topic_type(scan_topic))) {
      std::vector<std::string> have;
      for (const auto& t : bag.topics())
        if (replay::is_laser_scan_type(bag.topic_type(t))) have.push_back(t);
      throw std::runtime_error("topic '" + scan_topic + "' is not a sensor_msgs/LaserScan topic in " + path +
                               " (LaserScan topics: " + list_or_none(have) + ")");
    }
    if (!odom_topic.empty() && !replay::is_odometry_type(bag.topic_type(odom_topic)))
      throw std::runtime_error("topic '" + odom_topic + "' is not a nav_msgs/Odometry topic in " + path);
    scan_count_ = bag.message_count(scan_topic);
    message_count_ = scan_count_ + (odom_topic.empty() ? 0 : bag.message_count(odom_topic));
    return;
  }
  // MCAP: the summary names the topics and their types (a file cut short has none: the
  // scan then finds out as it goes)
  try {
    mcap::Reader r(path);
    summary_ = r.has_summary();
    if (r.has_summary()) {
      std::vector<std::string> scans;
      bool have_scan = false, have_odom = odom_topic.empty();
      for (const auto& [id, c] : r.channels()) {
        auto s = r.schemas().find(c.schema_id);
        const std::string type = s == r.schemas().end() ? "" : s->second.name;
        const bool is_scan = type == "sensor_msgs/msg/LaserScan";
        if (is_scan) scans.push_back(c.topic);
        std::uint64_t n = 0;
        if (r.statistics()) {
          auto it = r.statistics()->channel_message_counts.find(id);
          if (it != r.statistics()->channel_message_counts.end()) n = it->second;
        }
        if (c.topic == scan_topic && is_scan) {
          have_scan = true;
          scan_count_ += n;
          message_count_ += n;
        }
        if (!odom_topic.empty() && c.topic == odom_topic) {
          if (type != "nav_msgs/msg/Odometry")
            throw std::runtime_error("topic '" + odom_topic + "' is not a nav_msgs/Odometry topic in " + path +
                                     " (it is " + (type.empty() ? "without a schema" : type) + ")");
          have_odom = true;
          message_count_ += n;
        }
      }
      if (!have_scan)
        throw std::runtime_error("topic '" + scan_topic + "' is not a sensor_msgs/LaserScan topic in " + path +
                                 " (LaserScan topics: " + list_or_none(scans) + ")");
      if (!have_odom) throw std::runtime_error("topic '" + odom_topic + "' is not a nav_msgs/Odometry topic in " + path);
    }
    replay::McapOptions o;
    o.topics = {scan_topic, "", "", "", odom_topic, ""};
    d.mcap.emplace(path, o);
  } catch (const mcap::Error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

ScanInput::~ScanInput() = default;

void ScanInput::run(const std::function<void(const hal::LaserScan&, double)>& on_scan,
                    const std::function<void(const hal::Odometry&)>& on_odom) {
  Impl& d = *impl_;
  if (d.bag) {
    replay::BagReader& bag = *d.bag;
    std::vector<std::string> topics{d.scan_topic};
    if (!d.odom_topic.empty()) topics.push_back(d.odom_topic);
    std::vector<std::uint8_t> buf;
    replay::RosLaserScan ros_scan;
    replay::RosOdometry ros_odom;
    hal::LaserScan scan;
    hal::Odometry odom;
    for (const auto& m : bag.messages(topics)) {
      bag.read(m, buf);
      if (bag.connection(m).topic == d.odom_topic) {
        replay::deserialize(buf.data(), buf.size(), ros_odom);
        replay::to_hal(ros_odom, odom);
        on_odom(odom);
        continue;
      }
      replay::deserialize(buf.data(), buf.size(), ros_scan);
      replay::to_hal(ros_scan, scan);
      scan.header.stamp = replay::to_hal_time(ros_scan.header.stamp);
      on_scan(scan, ros_scan.header.stamp.seconds());
    }
    return;
  }
  struct Visitor : replay::SampleVisitor {
    const std::function<void(const hal::LaserScan&, double)>* scan;
    const std::function<void(const hal::Odometry&)>* odom;
    void on_laser(int, const hal::LaserScan& s) override {
      (*scan)(s, 1e-9 * static_cast<double>(s.header.stamp.time_since_epoch().count()));
    }
    void on_odometry(const hal::Odometry& o) override { (*odom)(o); }
  } v;
  v.scan = &on_scan;
  v.odom = &on_odom;
  mcap::ScanResult r;
  try {
    r = d.mcap->run(v);
  } catch (const mcap::Error& e) {
    throw std::runtime_error(d.path + ": " + e.what());
  }
  skipped_ = d.mcap->errors();
  if (skipped_ > 0)
    std::fprintf(stderr, "track-bag: %s: %zu messages did not decode and were skipped (last: %s)\n", d.path.c_str(),
                 skipped_, d.mcap->last_error().c_str());
  if (!r.complete)
    std::fprintf(stderr, "track-bag: %s is cut short: read up to byte %llu (%s)\n", d.path.c_str(),
                 static_cast<unsigned long long>(r.stopped_at), r.reason.c_str());
}

}  // namespace att::eval
