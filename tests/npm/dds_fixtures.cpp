// npm_dds_fixtures: the C++ side of the check of the DDS layer's bytes against
// @foxglove/rosmsg2-serialization (tests/npm/dds_check.js; ctest npm_dds_*). It starts DDS:
// run it through tests/dds/netns.sh (a network namespace with only lo), on the
// loopback-only Cyclone profile.
//   npm_dds_fixtures write DIR   for every top-level type of drivers/dds/ros2_types.idl: a
//                                value-initialised sample (as the ros2 sink starts every
//                                message: NULL strings, empty sequences), one with every
//                                field set (sequences of 1..3 elements) and one mixed (0..2
//                                elements), strings of 0..7 bytes (every alignment after
//                                them); each is written with dds_write on the idlc type and
//                                taken back as serialized bytes by a reader in the same
//                                participant (dds_takecdr, ddsi_serdata_to_ser): the bytes
//                                Cyclone sends. -> DIR/dds_ours.json [{type, value, hex}]
//   npm_dds_fixtures check DIR   DIR/dds_theirs.json (values and bytes of
//                                rosmsg2-serialization's MessageWriter): Cyclone makes a
//                                sample of each byte string (ddsi_serdata_from_ser_iov, which
//                                validates it against the type as on receipt), writes it
//                                (dds_writecdr) to the reader, which takes it as the idlc
//                                type (dds_take): its fields must be their values. A
//                                truncated copy must be refused.
// One line per type on stderr; exit 1 with the first failure.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <concepts>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "drivers/dds/dds.hpp"
#include "ros2_types.h"
#include "tests/dds/only_loopback.hpp"

using json = nlohmann::ordered_json;  // keys in the order of the fields
namespace fs = std::filesystem;

// ---- the fields of every idlc struct, by the names of the .msg files ----
// F(x) names the member and its JSON key alike: a member the IDL lacks does not compile, a
// field forgotten here is missing from the JSON, which dds_check.js refuses (it compares the
// keys with the .msg fields).
#define F(x) v(#x, m.x)
template <class V> void fields(V& v, builtin_interfaces_msg_dds__Time_& m) { F(sec); F(nanosec); }
template <class V> void fields(V& v, builtin_interfaces_msg_dds__Duration_& m) { F(sec); F(nanosec); }
template <class V> void fields(V& v, std_msgs_msg_dds__Header_& m) { F(stamp); F(frame_id); }
template <class V> void fields(V& v, std_msgs_msg_dds__ColorRGBA_& m) { F(r); F(g); F(b); F(a); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__Vector3_& m) { F(x); F(y); F(z); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__Point_& m) { F(x); F(y); F(z); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__Quaternion_& m) { F(x); F(y); F(z); F(w); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__Pose_& m) { F(position); F(orientation); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__Transform_& m) { F(translation); F(rotation); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__TransformStamped_& m) { F(header); F(child_frame_id); F(transform); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__Twist_& m) { F(linear); F(angular); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__PoseWithCovariance_& m) { F(pose); F(covariance); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__TwistWithCovariance_& m) { F(twist); F(covariance); }
template <class V> void fields(V& v, geometry_msgs_msg_dds__PointStamped_& m) { F(header); F(point); }
template <class V> void fields(V& v, tf2_msgs_msg_dds__TFMessage_& m) { F(transforms); }
template <class V> void fields(V& v, people_msgs_msg_dds__Person_& m) {
  F(name); F(position); F(velocity); F(reliability); F(tagnames); F(tags);
}
template <class V> void fields(V& v, people_msgs_msg_dds__People_& m) { F(header); F(people); }
template <class V> void fields(V& v, hri_msgs_msg_dds__IdsList_& m) { F(header); F(ids); }
template <class V> void fields(V& v, sensor_msgs_msg_dds__CompressedImage_& m) { F(header); F(format); F(data); }
template <class V> void fields(V& v, sensor_msgs_msg_dds__Image_& m) {
  F(header); F(height); F(width); F(encoding); F(is_bigendian); F(step); F(data);
}
template <class V> void fields(V& v, visualization_msgs_msg_dds__UVCoordinate_& m) { F(u); F(v); }
template <class V> void fields(V& v, visualization_msgs_msg_dds__MeshFile_& m) { F(filename); F(data); }
template <class V> void fields(V& v, visualization_msgs_msg_dds__Marker_& m) {
  F(header); F(ns); F(id); F(type); F(action); F(pose); F(scale); F(color); F(lifetime); F(frame_locked);
  F(points); F(colors); F(texture_resource); F(texture); F(uv_coordinates); F(text); F(mesh_resource);
  F(mesh_file); F(mesh_use_embedded_materials);
}
template <class V> void fields(V& v, visualization_msgs_msg_dds__MarkerArray_& m) { F(markers); }
template <class V> void fields(V& v, diagnostic_msgs_msg_dds__KeyValue_& m) { F(key); F(value); }
template <class V> void fields(V& v, diagnostic_msgs_msg_dds__DiagnosticStatus_& m) {
  F(level); F(name); F(message); F(hardware_id); F(values);
}
template <class V> void fields(V& v, diagnostic_msgs_msg_dds__DiagnosticArray_& m) { F(header); F(status); }
template <class V> void fields(V& v, sensor_msgs_msg_dds__LaserScan_& m) {
  F(header); F(angle_min); F(angle_max); F(angle_increment); F(time_increment); F(scan_time); F(range_min);
  F(range_max); F(ranges); F(intensities);
}
template <class V> void fields(V& v, sensor_msgs_msg_dds__PointField_& m) { F(name); F(offset); F(datatype); F(count); }
template <class V> void fields(V& v, sensor_msgs_msg_dds__PointCloud2_& m) {
  F(header); F(height); F(width); F(fields); F(is_bigendian); F(point_step); F(row_step); F(data); F(is_dense);
}
template <class V> void fields(V& v, sensor_msgs_msg_dds__JointState_& m) { F(header); F(name); F(position); F(velocity); F(effort); }
template <class V> void fields(V& v, nav_msgs_msg_dds__Odometry_& m) { F(header); F(child_frame_id); F(pose); F(twist); }
template <class V> void fields(V& v, attention_msgs_msg_dds__PointingGesture_& m) {
  F(header); F(person_id); F(eye_hand_origin); F(eye_hand_direction); F(elbow_hand_origin); F(elbow_hand_direction);
  F(target); F(target_position); F(distance); F(angle);
}
template <class V> void fields(V& v, attention_msgs_msg_dds__ShowingGesture_& m) {
  F(header); F(person_id); F(object); F(score); F(position); F(size);
}
template <class V> void fields(V& v, rmw_dds_common_msg_dds__Gid_& m) { F(data); }
template <class V> void fields(V& v, rmw_dds_common_msg_dds__NodeEntitiesInfo_& m) {
  F(node_namespace); F(node_name); F(reader_gid_seq); F(writer_gid_seq);
}
template <class V> void fields(V& v, rmw_dds_common_msg_dds__ParticipantEntitiesInfo_& m) { F(gid); F(node_entities_info_seq); }
template <class V> void fields(V& v, rmw_dds_common_humble_msg_dds__Gid_& m) { F(data); }
template <class V> void fields(V& v, rmw_dds_common_humble_msg_dds__NodeEntitiesInfo_& m) {
  F(node_namespace); F(node_name); F(reader_gid_seq); F(writer_gid_seq);
}
template <class V> void fields(V& v, rmw_dds_common_humble_msg_dds__ParticipantEntitiesInfo_& m) {
  F(gid); F(node_entities_info_seq);
}
#undef F

namespace {

template <class T> struct Tag { using type = T; };

// Every top-level type of ros2_types.idl (gen_dds.js TOP; dds_check.js checks the lists agree)
// with the descriptor the daemon writes or reads it with.
template <class Fn> void for_each_top(Fn&& fn) {
  using att::dds::Distro;
  fn(Tag<tf2_msgs_msg_dds__TFMessage_>{}, "tf2_msgs/msg/TFMessage", &tf2_msgs_msg_dds__TFMessage__desc);
  fn(Tag<people_msgs_msg_dds__People_>{}, "people_msgs/msg/People", &people_msgs_msg_dds__People__desc);
  fn(Tag<hri_msgs_msg_dds__IdsList_>{}, "hri_msgs/msg/IdsList", &hri_msgs_msg_dds__IdsList__desc);
  fn(Tag<visualization_msgs_msg_dds__MarkerArray_>{}, "visualization_msgs/msg/MarkerArray",
     &visualization_msgs_msg_dds__MarkerArray__desc);
  fn(Tag<diagnostic_msgs_msg_dds__DiagnosticArray_>{}, "diagnostic_msgs/msg/DiagnosticArray",
     &diagnostic_msgs_msg_dds__DiagnosticArray__desc);
  fn(Tag<sensor_msgs_msg_dds__LaserScan_>{}, "sensor_msgs/msg/LaserScan", &sensor_msgs_msg_dds__LaserScan__desc);
  fn(Tag<sensor_msgs_msg_dds__PointCloud2_>{}, "sensor_msgs/msg/PointCloud2", &sensor_msgs_msg_dds__PointCloud2__desc);
  fn(Tag<sensor_msgs_msg_dds__JointState_>{}, "sensor_msgs/msg/JointState", &sensor_msgs_msg_dds__JointState__desc);
  fn(Tag<sensor_msgs_msg_dds__Image_>{}, "sensor_msgs/msg/Image", &sensor_msgs_msg_dds__Image__desc);
  fn(Tag<sensor_msgs_msg_dds__CompressedImage_>{}, "sensor_msgs/msg/CompressedImage",
     &sensor_msgs_msg_dds__CompressedImage__desc);
  fn(Tag<nav_msgs_msg_dds__Odometry_>{}, "nav_msgs/msg/Odometry", &nav_msgs_msg_dds__Odometry__desc);
  fn(Tag<geometry_msgs_msg_dds__PointStamped_>{}, "geometry_msgs/msg/PointStamped",
     &geometry_msgs_msg_dds__PointStamped__desc);
  fn(Tag<attention_msgs_msg_dds__PointingGesture_>{}, "attention_msgs/msg/PointingGesture",
     &attention_msgs_msg_dds__PointingGesture__desc);
  fn(Tag<attention_msgs_msg_dds__ShowingGesture_>{}, "attention_msgs/msg/ShowingGesture",
     &attention_msgs_msg_dds__ShowingGesture__desc);
  // ros_discovery_info as the daemon writes it (drivers/dds Graph: discovery_descriptor)
  fn(Tag<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>{}, "rmw_dds_common/msg/ParticipantEntitiesInfo",
     att::dds::discovery_descriptor(Distro::kJazzy));
  fn(Tag<rmw_dds_common_humble_msg_dds__ParticipantEntitiesInfo_>{}, "rmw_dds_common_humble/msg/ParticipantEntitiesInfo",
     att::dds::discovery_descriptor(Distro::kHumble));
}

template <class T>
concept Sequence = requires(T s) {
  s._maximum;
  s._length;
  s._buffer;
  s._release;
};

[[noreturn]] void fail(const std::string& why) {
  std::cerr << "npm_dds_fixtures: FAIL " << why << "\n";
  std::exit(1);
}

// Deterministic values: every field set, numbers exact in float32 and in range of their type.
struct Filler {
  int k = 1;
  int min_len = 1, max_len = 3;  // sequence lengths
  std::string text() {
    std::string s = "s" + std::to_string(k++);
    s.resize(static_cast<std::size_t>(k % 8), 'x');  // 0..7 bytes: every alignment after a string
    return s;
  }
  template <class T> void fill(T& f) {
    if constexpr (std::is_same_v<T, bool>) {
      f = (k++ % 2) == 1;
    } else if constexpr (std::is_floating_point_v<T>) {
      f = static_cast<T>((k++ % 97) * 0.5 - 11.0);
    } else if constexpr (std::is_arithmetic_v<T>) {
      f = static_cast<T>(k++ % 120);
    } else if constexpr (std::is_same_v<T, char*>) {
      f = dds_string_dup(text().c_str());
    } else if constexpr (std::is_array_v<T> && std::is_same_v<std::remove_extent_t<T>, char>) {
      const std::string s = text();  // a bounded string (string<=256: char[257])
      std::memcpy(f, s.c_str(), s.size() + 1);
    } else if constexpr (std::is_array_v<T>) {
      for (auto& e : f) fill(e);
    } else if constexpr (Sequence<T>) {
      using E = std::remove_pointer_t<decltype(f._buffer)>;
      const auto n = static_cast<std::uint32_t>(min_len + (k++ % (max_len - min_len + 1)));
      f._length = f._maximum = n;
      f._release = true;
      f._buffer = n ? static_cast<E*>(dds_alloc(n * sizeof(E))) : nullptr;  // zeroed
      for (std::uint32_t i = 0; i < n; ++i) fill(f._buffer[i]);
    } else {
      auto v = [&](const char*, auto& x) { fill(x); };
      fields(v, f);
    }
  }
};

template <class T> json to_json(const T& f) {
  if constexpr (std::is_arithmetic_v<T>) {
    return f;
  } else if constexpr (std::is_same_v<T, char*>) {
    return std::string(f ? f : "");  // Cyclone writes a NULL string as ""
  } else if constexpr (std::is_array_v<T> && std::is_same_v<std::remove_extent_t<T>, char>) {
    return std::string(f);
  } else if constexpr (std::is_array_v<T>) {
    json a = json::array();
    for (const auto& e : f) a.push_back(to_json(e));
    return a;
  } else if constexpr (Sequence<T>) {
    json a = json::array();
    for (std::uint32_t i = 0; i < f._length; ++i) a.push_back(to_json(f._buffer[i]));
    return a;
  } else {
    json o = json::object();
    auto v = [&](const char* name, const auto& x) { o[name] = to_json(x); };
    fields(v, const_cast<T&>(f));
    return o;
  }
}

std::string hex(const std::vector<std::uint8_t>& b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::uint8_t x : b) {
    s += d[x >> 4];
    s += d[x & 15];
  }
  return s;
}
std::vector<std::uint8_t> unhex(const std::string& s) {
  std::vector<std::uint8_t> b;
  for (std::size_t i = 0; i + 1 < s.size(); i += 2)
    b.push_back(static_cast<std::uint8_t>(std::stoi(s.substr(i, 2), nullptr, 16)));
  return b;
}

template <class F> bool wait_for(F f, int ms = 5000) {
  for (int i = 0; i < ms / 5; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return f();
}

// A writer and a reader of one type in one participant (RELIABLE, KEEP_LAST 10).
struct Loop {
  dds_entity_t wr = 0, rd = 0;
  Loop(att::dds::Participant& p, const std::string& topic, const dds_topic_descriptor_t* d, const char* ros_type) {
    wr = p.writer(topic, d, ros_type, att::dds::Qos::kDefault);
    rd = p.reader(topic, d, ros_type, att::dds::Qos::kDefault);
    if (!wait_for([&] { return att::dds::matched_readers(wr) == 1; })) fail(topic + ": the reader does not match");
  }
  /// The next sample's serialized form (takes it); nullptr if none within 5 s.
  ddsi_serdata* take_cdr() {
    ddsi_serdata* sd[1] = {nullptr};
    dds_sample_info_t si[1];
    if (!wait_for([&] { return dds_takecdr(rd, sd, 1, si, DDS_ANY_STATE) == 1; })) return nullptr;
    return sd[0];
  }
};

std::vector<std::uint8_t> bytes_of(ddsi_serdata* sd) {
  std::vector<std::uint8_t> out(ddsi_serdata_size(sd));
  ddsi_serdata_to_ser(sd, 0, out.size(), out.data());
  return out;
}

json read_json(const fs::path& p) {
  std::ifstream f(p);
  if (!f) fail("cannot read " + p.string());
  return json::parse(f);
}

std::string topic_of(const char* ros_type) {
  std::string t = std::string("rt/npm_") + ros_type;
  for (char& c : t)
    if (c == '/') c = '_';
  return t;
}

void write(att::dds::Participant& p, const fs::path& dir) {
  json out = json::array();
  for_each_top([&](auto tag, const char* ros, const dds_topic_descriptor_t* d) {
    using T = typename decltype(tag)::type;
    Loop loop(p, topic_of(ros), d, ros);
    struct Case {
      const char* what;
      int k, min_len, max_len;
    };
    int n = 0;
    for (const Case c : {Case{"empty", 0, 0, 0}, Case{"full", 1, 1, 3}, Case{"mixed", 5, 0, 2}}) {
      T m{};
      if (c.k) {
        Filler fl;
        fl.k = c.k;
        fl.min_len = c.min_len;
        fl.max_len = c.max_len;
        fl.fill(m);
      }
      if (dds_write(loop.wr, &m) != DDS_RETCODE_OK) fail(std::string(ros) + ": dds_write failed");
      ddsi_serdata* sd = loop.take_cdr();
      if (!sd) fail(std::string(ros) + ": the sample did not arrive");
      out.push_back({{"type", ros}, {"case", c.what}, {"value", to_json(m)}, {"hex", hex(bytes_of(sd))}});
      ddsi_serdata_unref(sd);
      dds_sample_free(&m, d, DDS_FREE_CONTENTS);
      ++n;
    }
    std::cerr << "npm_dds_fixtures: " << ros << ": " << n << " samples through Cyclone\n";
  });
  std::ofstream f(dir / "dds_ours.json");
  f << out.dump(1) << "\n";
  if (!f) fail("cannot write " + (dir / "dds_ours.json").string());
}

void check(att::dds::Participant& p, const fs::path& dir) {
  const json theirs = read_json(dir / "dds_theirs.json");
  std::map<std::string, std::vector<const json*>> by_type;
  for (const json& e : theirs) by_type[e.at("type").get<std::string>()].push_back(&e);
  std::size_t done = 0;
  for_each_top([&](auto tag, const char* ros, const dds_topic_descriptor_t* d) {
    using T = typename decltype(tag)::type;
    const auto it = by_type.find(ros);
    if (it == by_type.end()) fail(std::string(ros) + ": no sample of theirs");
    Loop loop(p, topic_of(ros), d, ros);
    // the reader's sertype, from one sample of ours
    T zero{};
    if (dds_write(loop.wr, &zero) != DDS_RETCODE_OK) fail(std::string(ros) + ": dds_write failed");
    ddsi_serdata* first = loop.take_cdr();
    if (!first) fail(std::string(ros) + ": the sample did not arrive");
    const ddsi_sertype* type = first->type;
    for (const json* e : it->second) {
      std::vector<std::uint8_t> b = unhex(e->at("hex").get<std::string>());
      ddsrt_iovec_t iov{b.data(), static_cast<ddsrt_iov_len_t>(b.size())};
      ddsi_serdata* sd = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, b.size());
      if (!sd) fail(std::string(ros) + ": Cyclone refuses their bytes " + e->at("hex").get<std::string>());
      if (dds_writecdr(loop.wr, sd) != DDS_RETCODE_OK) fail(std::string(ros) + ": dds_writecdr failed");
      void* s[1] = {nullptr};
      dds_sample_info_t si[1];
      if (!wait_for([&] { return dds_take(loop.rd, s, si, 1, 1) == 1 && si[0].valid_data; }))
        fail(std::string(ros) + ": their sample did not arrive");
      const json got = to_json(*static_cast<T*>(s[0]));
      dds_return_loan(loop.rd, s, 1);
      if (got != e->at("value"))
        fail(std::string(ros) + ": Cyclone reads their bytes as\n  " + got.dump() + "\nthey wrote\n  " +
             e->at("value").dump());
      // cut short (by the last 4 bytes, or to the header): Cyclone's validation refuses it
      const std::size_t cut = b.size() > 8 ? b.size() - 4 : 4;
      ddsrt_iovec_t short_iov{b.data(), static_cast<ddsrt_iov_len_t>(cut)};
      if (ddsi_serdata* bad = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &short_iov, cut)) {
        ddsi_serdata_unref(bad);
        fail(std::string(ros) + ": Cyclone takes their bytes cut to " + std::to_string(cut) + " of " +
             std::to_string(b.size()));
      }
      ++done;
    }
    ddsi_serdata_unref(first);
    std::cerr << "npm_dds_fixtures: " << ros << ": Cyclone reads their " << it->second.size()
              << " samples as they wrote them and refuses them cut short\n";
    by_type.erase(it);
  });
  if (!by_type.empty()) fail("a type of theirs that the IDL does not have: " + by_type.begin()->first);
  std::cerr << "npm_dds_fixtures: ok: " << done << " samples of theirs\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "--help" || argc != 3 || (mode != "write" && mode != "check")) {
    std::cerr << "usage: npm_dds_fixtures write|check DIR  (through tests/dds/netns.sh; see tests/npm/dds_check.js)\n";
    return mode == "--help" ? 0 : 2;
  }
  const std::string others = att::testing::non_loopback_interfaces();
  if (!others.empty()) fail("network interfaces besides lo: " + others + "-- run through tests/dds/netns.sh");
  att::dds::ParticipantOptions o;
  o.domain = 19;
  o.config_file = att::testing::loopback_config();
  try {
    att::dds::Participant p(o);
    if (mode == "write") write(p, argv[2]);
    else check(p, argv[2]);
  } catch (const std::exception& e) {
    fail(e.what());
  }
  return 0;
}
