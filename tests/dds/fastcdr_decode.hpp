#pragma once
// Decoders of the ROS 2 messages the peer checks, written against the .msg files with
// eProsima Fast CDR (an implementation independent of attentiond's drivers/ros2msg and of
// Cyclone). Each throws (eprosima::fastcdr::exception::Exception) on malformed input.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

namespace att::testing {

struct RosTime { int32_t sec = 0; uint32_t nanosec = 0; double seconds() const { return sec + nanosec * 1e-9; } };
struct RosHeader { RosTime stamp; std::string frame_id; };
struct Vec3 { double x = 0, y = 0, z = 0; };
struct PersonMsg { std::string name; Vec3 position, velocity; double reliability = 0; std::vector<std::string> tagnames, tags; };
struct PeopleMsg { RosHeader header; std::vector<PersonMsg> people; };
struct IdsListMsg { RosHeader header; std::vector<std::string> ids; };
struct TransformMsg { RosHeader header; std::string child; Vec3 t; std::array<double, 4> q{}; };
struct PointingMsg {
  RosHeader header;
  std::string person_id;
  Vec3 eye_hand_origin, eye_hand_direction, elbow_hand_origin, elbow_hand_direction;
  std::string target;
  Vec3 target_position;
  double distance = 0, angle = 0;
};
struct ShowingMsg { RosHeader header; std::string person_id, object; double score = 0; Vec3 position, size; };
struct MarkerMsg { RosHeader header; std::string ns; int32_t id = 0, type = 0, action = 0; Vec3 position; std::string text; };
struct KeyValueMsg { std::string key, value; };
struct DiagStatusMsg { uint8_t level = 0; std::string name, message, hardware_id; std::vector<KeyValueMsg> values; };
struct DiagArrayMsg { RosHeader header; std::vector<DiagStatusMsg> status; };
struct NodeInfoMsg { std::string ns, name; std::vector<std::vector<uint8_t>> readers, writers; };
struct ParticipantInfoMsg { std::vector<uint8_t> gid; std::vector<NodeInfoMsg> nodes; };

class Dec {
 public:
  explicit Dec(const std::vector<uint8_t>& b)
      : buf_(reinterpret_cast<char*>(const_cast<uint8_t*>(b.data())), b.size()),
        cdr_(buf_, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR) {
    cdr_.read_encapsulation();
  }
  template <class T> T get() { T v{}; cdr_ >> v; return v; }
  RosHeader header() { RosHeader h; cdr_ >> h.stamp.sec >> h.stamp.nanosec >> h.frame_id; return h; }
  Vec3 vec() { Vec3 v; cdr_ >> v.x >> v.y >> v.z; return v; }
  std::vector<std::string> strings() { std::vector<std::string> v; cdr_ >> v; return v; }
  uint32_t count() { return get<uint32_t>(); }
  std::vector<uint8_t> gid(std::size_t n) {
    std::vector<uint8_t> g(n);
    for (auto& x : g) cdr_ >> x;
    return g;
  }

 private:
  eprosima::fastcdr::FastBuffer buf_;
  eprosima::fastcdr::Cdr cdr_;
};

inline PeopleMsg decode_people(const std::vector<uint8_t>& b) {
  Dec d(b);
  PeopleMsg m;
  m.header = d.header();
  for (uint32_t i = 0, n = d.count(); i < n; ++i) {
    PersonMsg p;
    p.name = d.get<std::string>();
    p.position = d.vec();
    p.velocity = d.vec();
    p.reliability = d.get<double>();
    p.tagnames = d.strings();
    p.tags = d.strings();
    m.people.push_back(p);
  }
  return m;
}
inline IdsListMsg decode_ids(const std::vector<uint8_t>& b) {
  Dec d(b);
  IdsListMsg m;
  m.header = d.header();
  m.ids = d.strings();
  return m;
}
inline std::vector<TransformMsg> decode_tf(const std::vector<uint8_t>& b) {
  Dec d(b);
  std::vector<TransformMsg> out;
  for (uint32_t i = 0, n = d.count(); i < n; ++i) {
    TransformMsg t;
    t.header = d.header();
    t.child = d.get<std::string>();
    t.t = d.vec();
    for (auto& q : t.q) q = d.get<double>();
    out.push_back(t);
  }
  return out;
}
inline PointingMsg decode_pointing(const std::vector<uint8_t>& b) {
  Dec d(b);
  PointingMsg m;
  m.header = d.header();
  m.person_id = d.get<std::string>();
  m.eye_hand_origin = d.vec();
  m.eye_hand_direction = d.vec();
  m.elbow_hand_origin = d.vec();
  m.elbow_hand_direction = d.vec();
  m.target = d.get<std::string>();
  m.target_position = d.vec();
  m.distance = d.get<double>();
  m.angle = d.get<double>();
  return m;
}
inline ShowingMsg decode_showing(const std::vector<uint8_t>& b) {
  Dec d(b);
  ShowingMsg m;
  m.header = d.header();
  m.person_id = d.get<std::string>();
  m.object = d.get<std::string>();
  m.score = d.get<double>();
  m.position = d.vec();
  m.size = d.vec();
  return m;
}
inline DiagArrayMsg decode_diagnostics(const std::vector<uint8_t>& b) {
  Dec d(b);
  DiagArrayMsg m;
  m.header = d.header();
  for (uint32_t i = 0, n = d.count(); i < n; ++i) {
    DiagStatusMsg s;
    s.level = d.get<uint8_t>();
    s.name = d.get<std::string>();
    s.message = d.get<std::string>();
    s.hardware_id = d.get<std::string>();
    for (uint32_t k = 0, nk = d.count(); k < nk; ++k) {
      KeyValueMsg kv;
      kv.key = d.get<std::string>();
      kv.value = d.get<std::string>();
      s.values.push_back(kv);
    }
    m.status.push_back(s);
  }
  return m;
}
inline std::vector<MarkerMsg> decode_markers(const std::vector<uint8_t>& b) {
  Dec d(b);
  std::vector<MarkerMsg> out;
  for (uint32_t i = 0, n = d.count(); i < n; ++i) {
    MarkerMsg m;
    m.header = d.header();
    m.ns = d.get<std::string>();
    m.id = d.get<int32_t>();
    m.type = d.get<int32_t>();
    m.action = d.get<int32_t>();
    m.position = d.vec();
    for (int k = 0; k < 4; ++k) d.get<double>();  // orientation
    d.vec();                                       // scale
    for (int k = 0; k < 4; ++k) d.get<float>();    // color
    d.get<int32_t>(), d.get<uint32_t>();           // lifetime
    d.get<bool>();                                 // frame_locked
    for (uint32_t k = 0, np = d.count(); k < np; ++k) d.vec();
    for (uint32_t k = 0, nc = d.count(); k < nc; ++k)
      for (int j = 0; j < 4; ++j) d.get<float>();
    d.get<std::string>();                          // texture_resource
    d.header(), d.get<std::string>();              // texture: header, format
    for (uint32_t k = 0, nd = d.count(); k < nd; ++k) d.get<uint8_t>();
    for (uint32_t k = 0, nu = d.count(); k < nu; ++k) d.get<float>(), d.get<float>();
    m.text = d.get<std::string>();
    d.get<std::string>();                          // mesh_resource
    d.get<std::string>();                          // mesh_file.filename
    for (uint32_t k = 0, nd = d.count(); k < nd; ++k) d.get<uint8_t>();
    d.get<bool>();                                 // mesh_use_embedded_materials
    out.push_back(m);
  }
  return out;
}

/// gid_size: 24 (Humble) or 16 (Iron and later).
inline ParticipantInfoMsg decode_participant_info(const std::vector<uint8_t>& b, std::size_t gid_size) {
  Dec d(b);
  ParticipantInfoMsg m;
  m.gid = d.gid(gid_size);
  for (uint32_t i = 0, n = d.count(); i < n; ++i) {
    NodeInfoMsg node;
    node.ns = d.get<std::string>();
    node.name = d.get<std::string>();
    for (uint32_t k = 0, nk = d.count(); k < nk; ++k) node.readers.push_back(d.gid(gid_size));
    for (uint32_t k = 0, nk = d.count(); k < nk; ++k) node.writers.push_back(d.gid(gid_size));
    m.nodes.push_back(node);
  }
  return m;
}

}  // namespace att::testing
