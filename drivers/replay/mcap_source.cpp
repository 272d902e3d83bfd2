#include "drivers/replay/mcap_source.hpp"

#include <sstream>
#include <stdexcept>

#include "drivers/ros2msg/convert.hpp"

namespace att::drivers::replay {
namespace {

const char* kRoleNames[kMcapRoles] = {"laser_low", "laser_high", "tof", "colour", "odometry", "joints"};

bool type_fits(std::size_t role, const std::string& t) {
  switch (role) {
    case 0:
    case 1: return t == "sensor_msgs/msg/LaserScan";
    case 2: return t == "sensor_msgs/msg/PointCloud2";
    case 3: return t == "sensor_msgs/msg/Image" || t == "sensor_msgs/msg/CompressedImage";
    case 4: return t == "nav_msgs/msg/Odometry";
    default: return t == "sensor_msgs/msg/JointState";
  }
}

std::string accepted(std::size_t role) {
  switch (role) {
    case 0:
    case 1: return "sensor_msgs/msg/LaserScan";
    case 2: return "sensor_msgs/msg/PointCloud2";
    case 3: return "sensor_msgs/msg/Image or sensor_msgs/msg/CompressedImage";
    case 4: return "nav_msgs/msg/Odometry";
    default: return "sensor_msgs/msg/JointState";
  }
}

// "w h fx fy cx cy k1 k2 [amplitude_max]" (daemon/sinks/record.cpp)
bool parse_intrinsics(const std::string& s, hal::Intrinsics& k, float* amp) {
  std::istringstream in(s);
  in >> k.width >> k.height >> k.fx >> k.fy >> k.cx >> k.cy >> k.k1 >> k.k2;
  if (!in) return false;
  float a = 0;
  if (amp && (in >> a)) *amp = a;
  return k.width > 0 && k.height > 0;
}

struct Stop {};

}  // namespace

struct McapSource::Decoders {
  ros2msg::LaserScan scan;
  ros2msg::Odometry odom;
  ros2msg::JointState joints;
  ros2msg::PointCloud2 cloud;
  ros2msg::Image image;
  ros2msg::CompressedImage jpeg;
  hal::LaserScan h_scan;
  hal::Odometry h_odom;
  hal::JointStates h_joints;
  hal::TofFrame h_tof;
  hal::ColourImage h_colour;
  struct Route {
    int role = -1;  // -1: not replayed
    bool compressed = false;
    hal::Intrinsics k;
    bool has_k = false;
    float amp = 1.f;
  };
  std::map<const mcap::Channel*, Route> routes;
};

McapSource::McapSource(const std::string& path, McapOptions options)
    : path_(path), opt_(std::move(options)), reader_(std::make_unique<mcap::Reader>(path)),
      dec_(std::make_unique<Decoders>()) {
  for (const auto& [id, c] : reader_->channels()) {
    for (std::size_t r = 0; r < kMcapRoles; ++r) {
      if (opt_.topics[r].empty() || c.topic != opt_.topics[r]) continue;
      auto s = reader_->schemas().find(c.schema_id);
      const std::string type = s == reader_->schemas().end() ? "(no schema)" : s->second.name;
      if (!type_fits(r, type))
        throw std::runtime_error(path + ": topic " + c.topic + " (for " + kRoleNames[r] + ") is " + type + ", not " +
                                 accepted(r));
      if (c.message_encoding != "cdr")
        throw std::runtime_error(path + ": topic " + c.topic + " is encoded '" + c.message_encoding + "', not cdr");
    }
  }
}

McapSource::~McapSource() = default;

bool McapSource::has(std::size_t role) const {
  if (role >= kMcapRoles || opt_.topics[role].empty()) return false;
  if (!reader_->has_summary()) return true;
  for (const auto& [id, c] : reader_->channels())
    if (c.topic == opt_.topics[role]) return true;
  return false;
}

std::string McapSource::recorded(const std::string& key) {
  if (!recorded_read_) {
    recorded_read_ = true;
    mcap::Reader r(path_);
    try {
      r.read_messages([](const mcap::Message&) { throw Stop{}; });
    } catch (const Stop&) {
    } catch (const mcap::Error&) {
    }
    for (const auto& m : r.metadata())
      if (m.name == "attentiond.config") recorded_ = m.metadata;
  }
  auto it = recorded_.find(key);
  return it == recorded_.end() ? std::string() : it->second;
}

mcap::ScanResult McapSource::run(SampleVisitor& v, const std::function<bool()>& keep_going) {
  Decoders& d = *dec_;
  auto route = [&](const mcap::Channel* c) -> Decoders::Route& {
    auto it = d.routes.find(c);
    if (it != d.routes.end()) return it->second;
    Decoders::Route r;
    for (std::size_t i = 0; i < kMcapRoles; ++i) {
      if (opt_.topics[i].empty() || c->topic != opt_.topics[i]) continue;
      auto s = reader_->schemas().find(c->schema_id);
      const std::string type = s == reader_->schemas().end() ? "" : s->second.name;
      if (!type_fits(i, type) || c->message_encoding != "cdr") break;  // (files without a summary)
      r.role = static_cast<int>(i);
      r.compressed = type == "sensor_msgs/msg/CompressedImage";
      auto md = c->metadata.find("attentiond.intrinsics");
      r.amp = opt_.tof_amplitude_max;
      if (md != c->metadata.end()) r.has_k = parse_intrinsics(md->second, r.k, i == 2 ? &r.amp : nullptr);
      const hal::Intrinsics& given = i == 2 ? opt_.tof_intrinsics : opt_.colour_intrinsics;
      if (!r.has_k && given.width > 0) {
        r.k = given;
        r.has_k = true;
      }
    }
    return d.routes.emplace(c, r).first->second;
  };
  auto stamp_or = [](hal::SampleHeader& h, uint64_t log_time) {
    if (h.stamp == hal::Time{}) h.stamp = hal::Time(std::chrono::nanoseconds(static_cast<int64_t>(log_time)));
  };
  try {
    return reader_->read_messages([&](const mcap::Message& m) {
      if (keep_going && !keep_going()) throw Stop{};
      Decoders::Route& r = route(m.channel);
      if (r.role < 0) return;
      const uint8_t* p = m.data.data();
      const size_t n = m.data.size();
      try {
        switch (r.role) {
          case 0:
          case 1:
            ros2msg::decode(p, n, d.scan);
            ros2msg::to_hal(d.scan, d.h_scan);
            stamp_or(d.h_scan.header, m.log_time);
            d.h_scan.header.seq = m.sequence;
            v.on_laser(r.role, d.h_scan);
            break;
          case 2: {
            ros2msg::decode(p, n, d.cloud);
            ros2msg::TofOptions o{r.has_k ? &r.k : nullptr, r.amp};
            ros2msg::to_hal(d.cloud, d.h_tof, o);
            stamp_or(d.h_tof.header, m.log_time);
            d.h_tof.header.seq = m.sequence;
            v.on_tof(d.h_tof);
            break;
          }
          case 3:
            if (r.compressed) {
              ros2msg::decode(p, n, d.jpeg);
              ros2msg::to_hal(d.jpeg, d.h_colour, r.k);
            } else {
              ros2msg::decode(p, n, d.image);
              ros2msg::to_hal(d.image, d.h_colour, r.k);
            }
            stamp_or(d.h_colour.header, m.log_time);
            d.h_colour.header.seq = m.sequence;
            v.on_colour(d.h_colour);
            break;
          case 4:
            ros2msg::decode(p, n, d.odom);
            ros2msg::to_hal(d.odom, d.h_odom);
            stamp_or(d.h_odom.header, m.log_time);
            d.h_odom.header.seq = m.sequence;
            v.on_odometry(d.h_odom);
            break;
          default:
            ros2msg::decode(p, n, d.joints);
            ros2msg::to_hal(d.joints, d.h_joints);
            stamp_or(d.h_joints.header, m.log_time);
            d.h_joints.header.seq = m.sequence;
            v.on_joints(d.h_joints);
            break;
        }
      } catch (const cdr::Error& e) {
        ++errors_;
        last_error_ = m.channel->topic + " at byte " + std::to_string(m.file_offset) + ": " + e.what();
      } catch (const ros2msg::ConvertError& e) {
        ++errors_;
        last_error_ = m.channel->topic + " at byte " + std::to_string(m.file_offset) + ": " + e.what();
      }
    });
  } catch (const Stop&) {
    mcap::ScanResult r;
    r.reason = "stopped";
    return r;
  }
}

}  // namespace att::drivers::replay
