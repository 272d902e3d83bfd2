// npm_fixtures: the C++ side of the checks against the official JavaScript libraries
// (tests/npm/check.js; ctest label npm).
//   npm_fixtures write DIR   CDR samples of every type (cdr_ours.json) and MCAP files of
//                            ours (ours_{none,lz4,zstd}.mcap, ours_cut.mcap) with what
//                            they hold (ours_expect.json), for check.js to judge
//   npm_fixtures check DIR   decodes what check.js wrote with the JavaScript libraries
//                            (cdr_theirs.json, theirs.mcap + theirs_expect.json)
// Results (one line per check) on stderr; exit 1 with the first failure.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <nlohmann/json.hpp>

#include "drivers/mcap/mcap.hpp"
#include "drivers/ros2msg/messages.hpp"

using nlohmann::json;
using namespace att;
namespace fs = std::filesystem;

namespace {

template <class T> struct is_vec : std::false_type {};
template <class T> struct is_vec<std::vector<T>> : std::true_type {};
template <class T> struct is_arr : std::false_type {};
template <class T, size_t N> struct is_arr<std::array<T, N>> : std::true_type {};

template <class F> json to_json(const F& f) {
  if constexpr (std::is_same_v<F, bool>) {
    return f;
  } else if constexpr (std::is_arithmetic_v<F> || std::is_same_v<F, std::string>) {
    return f;
  } else if constexpr (is_vec<F>::value || is_arr<F>::value) {
    json a = json::array();
    for (const auto& e : f) a.push_back(to_json(e));
    return a;
  } else {
    json o = json::object();
    auto v = [&](const char* name, const auto& x) { o[name] = to_json(x); };
    ros2msg::visit_fields(v, f);
    return o;
  }
}

// Deterministic sample values: every field set, numbers exact in float32.
struct Filler {
  int k = 1;
  template <class F> void fill(F& f) {
    if constexpr (std::is_same_v<F, bool>) {
      f = (k++ % 2) == 1;
    } else if constexpr (std::is_floating_point_v<F>) {
      f = static_cast<F>((k++ % 97) * 0.5 - 11.0);
    } else if constexpr (std::is_arithmetic_v<F>) {
      f = static_cast<F>(k++ % 120);
    } else if constexpr (std::is_same_v<F, std::string>) {
      f = "s" + std::to_string(k++);
      f.resize(static_cast<size_t>(k % 7) + 1, 'x');  // lengths 1..7: every string alignment
    } else if constexpr (is_vec<F>::value) {
      f.resize(static_cast<size_t>(k % 3) + 1);  // 1..3 elements
      ++k;
      for (auto& e : f) fill(e);
    } else if constexpr (is_arr<F>::value) {
      for (auto& e : f) fill(e);
    } else {
      auto v = [&](const char*, auto& x) { fill(x); };
      ros2msg::visit_fields(v, f);
    }
  }
};

std::string hex(const std::vector<uint8_t>& b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (uint8_t x : b) {
    s += d[x >> 4];
    s += d[x & 15];
  }
  return s;
}
std::vector<uint8_t> unhex(const std::string& s) {
  std::vector<uint8_t> b;
  for (size_t i = 0; i + 1 < s.size(); i += 2) b.push_back(static_cast<uint8_t>(std::stoi(s.substr(i, 2), nullptr, 16)));
  return b;
}

using AllTypes = std::tuple<ros2msg::Time, ros2msg::Duration, ros2msg::Header, ros2msg::ColorRGBA, ros2msg::Point,
                            ros2msg::Vector3, ros2msg::Quaternion, ros2msg::Pose, ros2msg::Transform,
                            ros2msg::TransformStamped, ros2msg::PointStamped, ros2msg::Twist,
                            ros2msg::PoseWithCovariance, ros2msg::TwistWithCovariance, ros2msg::LaserScan,
                            ros2msg::PointField, ros2msg::PointCloud2, ros2msg::CompressedImage, ros2msg::Image,
                            ros2msg::JointState, ros2msg::Odometry, ros2msg::TFMessage, ros2msg::UVCoordinate,
                            ros2msg::MeshFile, ros2msg::Marker, ros2msg::MarkerArray, ros2msg::Log,
                            ros2msg::KeyValue, ros2msg::DiagnosticStatus, ros2msg::DiagnosticArray>;

template <class Fn> void for_each_type(Fn&& fn) {
  std::apply([&](auto... t) { (fn(t), ...); }, AllTypes{});
}

[[noreturn]] void fail(const std::string& why) {
  std::cerr << "npm_fixtures: FAIL " << why << "\n";
  std::exit(1);
}

json read_json(const fs::path& p) {
  std::ifstream f(p);
  if (!f) fail("cannot read " + p.string());
  return json::parse(f);
}
void write_json(const fs::path& p, const json& j) {
  std::ofstream f(p);
  f << j.dump(1) << "\n";
  if (!f) fail("cannot write " + p.string());
}

// ---- write ----
void write_cdr(const fs::path& dir) {
  json out = json::array();
  for_each_type([&](auto t) {
    using T = decltype(t);
    T empty{};
    T full{};
    Filler fl;
    fl.fill(full);
    for (const T* m : {&empty, &full}) {
      std::vector<uint8_t> b;
      ros2msg::encode(*m, b);
      out.push_back({{"type", std::string(ros2msg::type_name<T>())},
                     {"schema", std::string(ros2msg::schema_text<T>())},
                     {"value", to_json(*m)},
                     {"hex", hex(b)}});
    }
  });
  write_json(dir / "cdr_ours.json", out);
  std::cerr << "npm_fixtures: wrote " << out.size() << " CDR samples of " << std::tuple_size_v<AllTypes> << " types\n";
}

json write_mcap(const fs::path& path, const std::string& compression, int scans) {
  mcap::WriterOptions o;
  o.compression = compression;
  o.chunk_size = 16 * 1024;
  mcap::Writer w(path.string(), o);
  w.write_metadata({"rosbag2", {{"serialized_bag_info", "rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n"}}});
  auto schema = [&](auto t) {
    using T = decltype(t);
    return w.add_schema(std::string(ros2msg::type_name<T>()), "ros2msg", ros2msg::schema_text<T>());
  };
  const std::string qos = "- history: 3\n  depth: 0\n  reliability: 2\n  durability: 2\n";
  uint16_t c_scan = w.add_channel(schema(ros2msg::LaserScan{}), "/scan_front", "cdr", {{"offered_qos_profiles", qos}});
  uint16_t c_odom = w.add_channel(schema(ros2msg::Odometry{}), "/odom", "cdr", {{"offered_qos_profiles", qos}});
  uint16_t c_tf = w.add_channel(schema(ros2msg::TFMessage{}), "/tf", "cdr", {{"offered_qos_profiles", qos}});
  uint16_t c_mk = w.add_channel(schema(ros2msg::MarkerArray{}), "/attentiond/markers", "cdr");
  std::vector<uint8_t> b;
  json counts = json::object();
  for (int i = 0; i < scans; ++i) {
    uint64_t t = 1'700'000'000'000'000'000ull + static_cast<uint64_t>(i) * 25'000'000ull;
    ros2msg::LaserScan s;
    s.header.stamp = {static_cast<int32_t>(t / 1'000'000'000), static_cast<uint32_t>(t % 1'000'000'000)};
    s.header.frame_id = "laser_front";
    s.ranges.assign(541, 2.0f + static_cast<float>(i % 10));
    s.intensities.assign(541, 100.0f);
    ros2msg::encode(s, b);
    w.write(c_scan, t, t, b, static_cast<uint32_t>(i));
    if (i % 2 == 0) {
      ros2msg::Odometry od;
      od.header = s.header;
      od.header.frame_id = "odom";
      od.child_frame_id = "base_link";
      od.pose.pose.position.x = 0.01 * i;
      ros2msg::encode(od, b);
      w.write(c_odom, t + 1, t + 1, b);
      ros2msg::TFMessage tf;
      tf.transforms.resize(2);
      tf.transforms[0].header = od.header;
      tf.transforms[0].child_frame_id = "base_link";
      tf.transforms[1].header = od.header;
      tf.transforms[1].header.frame_id = "base_link";
      tf.transforms[1].child_frame_id = "head";
      ros2msg::encode(tf, b);
      w.write(c_tf, t + 2, t + 2, b);
    }
    if (i % 10 == 0) {
      ros2msg::MarkerArray ma;
      ma.markers.resize(3);
      for (int k = 0; k < 3; ++k) {
        ma.markers[k].header = s.header;
        ma.markers[k].ns = "persons";
        ma.markers[k].id = k;
        ma.markers[k].type = ros2msg::Marker::CYLINDER;
        ma.markers[k].text = "person " + std::to_string(k);
      }
      ros2msg::encode(ma, b);
      w.write(c_mk, t + 3, t + 3, b);
    }
  }
  w.close();
  counts["/scan_front"] = scans;
  counts["/odom"] = (scans + 1) / 2;
  counts["/tf"] = (scans + 1) / 2;
  counts["/attentiond/markers"] = (scans + 9) / 10;
  mcap::Reader r(path.string());
  return {{"file", path.filename().string()},
          {"compression", compression},
          {"messages", w.messages_written()},
          {"chunks", r.chunk_indexes().size()},
          {"counts", counts}};
}

void write_mcaps(const fs::path& dir) {
  json files = json::array();
  for (const char* c : {"", "lz4", "zstd"}) {
    std::string name = std::string("ours_") + (c[0] ? c : "none") + ".mcap";
    files.push_back(write_mcap(dir / name, c, 400));
  }
  // a crash: the zstd file cut in the middle of its data section
  std::vector<uint8_t> whole;
  {
    std::ifstream f(dir / "ours_zstd.mcap", std::ios::binary);
    whole.assign(std::istreambuf_iterator<char>(f), {});
  }
  size_t cut = whole.size() * 6 / 10;
  {
    std::ofstream f(dir / "ours_cut.mcap", std::ios::binary);
    f.write(reinterpret_cast<const char*>(whole.data()), static_cast<std::streamsize>(cut));
  }
  mcap::Reader r((dir / "ours_cut.mcap").string());
  std::map<std::string, uint64_t> counts;
  mcap::ScanResult res = r.read_messages([&](const mcap::Message& m) { ++counts[m.channel->topic]; });
  if (res.complete || res.messages == 0) fail("the cut file reads as complete or empty");
  std::cerr << "npm_fixtures: cut file: " << res.messages << " messages up to byte " << res.stopped_at << " of " << cut
            << " (" << res.reason << ")\n";
  write_json(dir / "ours_expect.json", {{"files", files},
                                         {"cut", {{"file", "ours_cut.mcap"}, {"messages", res.messages},
                                                  {"counts", counts}}}});
  std::cerr << "npm_fixtures: wrote 3 MCAP files of " << files[0]["messages"] << " messages each and a cut one\n";
}

// ---- check ----
template <class T> void check_one(const json& e, int& n) {
  std::vector<uint8_t> b = unhex(e.at("hex").get<std::string>());
  T m;
  try {
    ros2msg::decode(b.data(), b.size(), m);
  } catch (const std::exception& ex) {
    fail(std::string("decoding their ") + std::string(ros2msg::type_name<T>()) + ": " + ex.what());
  }
  json got = to_json(m);
  if (got != e.at("value"))
    fail("their " + std::string(ros2msg::type_name<T>()) + " decodes to " + got.dump() + ", they wrote " + e.at("value").dump());
  std::vector<uint8_t> again;
  ros2msg::encode(m, again);
  if (again != b) fail("their " + std::string(ros2msg::type_name<T>()) + " re-encodes to different bytes");
  ++n;
}

void check_cdr(const fs::path& dir) {
  json in = read_json(dir / "cdr_theirs.json");
  int n = 0;
  std::set<std::string> types;
  for (const auto& e : in) {
    std::string type = e.at("type");
    bool known = false;
    for_each_type([&](auto t) {
      using T = decltype(t);
      if (type == ros2msg::type_name<T>()) {
        known = true;
        check_one<T>(e, n);
      }
    });
    if (!known) fail("unknown type " + type);
    types.insert(type);
  }
  if (types.size() != std::tuple_size_v<AllTypes>)
    fail("their samples cover " + std::to_string(types.size()) + " types, not " + std::to_string(std::tuple_size_v<AllTypes>));
  std::cerr << "npm_fixtures: ok: " << n << " CDR samples written by @foxglove/rosmsg2-serialization decode to their values and re-encode byte for byte\n";
}

void check_mcap(const fs::path& dir, const json& want) {
  std::string file = want.at("file");
  mcap::Reader r((dir / file).string());
  if (r.profile() != want.at("profile")) fail("their profile is " + r.profile());
  if (!r.has_summary() || !r.statistics()) fail("their file has no summary/statistics for our reader");
  std::map<std::string, uint64_t> counts;
  uint64_t decoded = 0;
  mcap::ScanResult res = r.read_messages([&](const mcap::Message& m) {
    ++counts[m.channel->topic];
    const auto& s = r.schemas().at(m.channel->schema_id);
    if (s.name == "sensor_msgs/msg/LaserScan") {
      ros2msg::LaserScan scan;
      ros2msg::decode(m.data.data(), m.data.size(), scan);
      if (scan.ranges.size() != want.at("scan_ranges").get<size_t>()) fail("their scan has " + std::to_string(scan.ranges.size()) + " ranges");
      ++decoded;
    } else if (s.name == "nav_msgs/msg/Odometry") {
      ros2msg::Odometry od;
      ros2msg::decode(m.data.data(), m.data.size(), od);
      if (od.child_frame_id != "base_link") fail("their odometry child frame is " + od.child_frame_id);
      ++decoded;
    }
  });
  if (!res.complete) fail("their file reads incomplete: " + res.reason);
  if (!res.data_crc_checked) std::cerr << "npm_fixtures: note: their DataEnd has no CRC\n";
  json got = counts;
  if (got != want.at("counts")) fail("their message counts " + got.dump() + ", expected " + want.at("counts").dump());
  if (r.statistics()->message_count != res.messages) fail("their statistics disagree with the messages read");
  bool rosbag2 = false;
  for (const auto& m : r.metadata()) rosbag2 |= m.name == "rosbag2" && m.metadata.count("serialized_bag_info");
  if (!rosbag2) fail("their rosbag2 metadata record was not read");
  if (want.at("chunked").get<bool>() != !r.chunk_indexes().empty()) fail(file + ": chunk indexes unexpected");
  if (decoded != res.messages) fail(file + ": not every message decoded");
  std::cerr << "npm_fixtures: ok: " << file << " (" << r.library() << ", " << r.chunk_indexes().size() << " chunks"
            << (r.chunk_indexes().empty() ? std::string() : ", " + r.chunk_indexes().at(0).compression) << "): "
            << res.messages << " messages, all decoded, counts per topic match\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "--help" || argc != 3 || (mode != "write" && mode != "check")) {
    std::cerr << "usage: npm_fixtures write|check DIR\n"
                 "  write: CDR samples and MCAP files of ours for tests/npm/check.js\n"
                 "  check: decode what check.js wrote with the JavaScript libraries\n";
    return mode == "--help" ? 0 : 2;
  }
  fs::path dir = argv[2];
  try {
    if (mode == "write") {
      fs::create_directories(dir);
      write_cdr(dir);
      write_mcaps(dir);
    } else {
      check_cdr(dir);
      json want = read_json(dir / "theirs_expect.json");
      for (const auto& f : want.at("files")) check_mcap(dir, f);
      if (want.at("files").size() != 2) fail("expected two files of theirs");
    }
  } catch (const std::exception& e) {
    fail(e.what());
  }
  return 0;
}
