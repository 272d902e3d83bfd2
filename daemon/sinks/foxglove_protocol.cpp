#include "daemon/sinks/foxglove_protocol.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "daemon/sinks/diagnostics.hpp"
#include "drivers/ros2msg/messages.hpp"

namespace att::daemon::foxglove {

namespace {

template <class T>
void put_le(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof v);  // little-endian host (drivers/ros2msg/cdr.cpp checks)
}

}  // namespace

const std::array<ChannelDef, kChannels>& channels() {
  static const std::array<ChannelDef, kChannels> c{{
      {Ch::kScanLow, "/scan_low", "sensor_msgs/msg/LaserScan", true},
      {Ch::kScanHigh, "/scan_high", "sensor_msgs/msg/LaserScan", true},
      {Ch::kCloud, "/tof/points", "sensor_msgs/msg/PointCloud2", true},
      {Ch::kImage, "/colour/image/compressed", "sensor_msgs/msg/CompressedImage", true},
      {Ch::kTf, "/tf", "tf2_msgs/msg/TFMessage", false},
      {Ch::kPersons, "/persons", "visualization_msgs/msg/MarkerArray", false},
      {Ch::kGestures, "/gestures", "visualization_msgs/msg/MarkerArray", false},
      {Ch::kEvents, "/events", "rcl_interfaces/msg/Log", false},
      {Ch::kDiagnostics, "/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", false},
      {Ch::kJoints, "/joint_states", "sensor_msgs/msg/JointState", false},
      {Ch::kOdom, "/odom", "nav_msgs/msg/Odometry", false},
  }};
  return c;
}

const ChannelDef* channel(std::uint32_t id) {
  if (id < 1 || id > kChannels) return nullptr;
  return &channels()[id - 1];
}

nlohmann::json server_info(const std::string& session_id, bool fake) {
  return {{"op", "serverInfo"},
          {"name", "attentiond"},
          {"capabilities", {"clientPublish", "parameters", "parametersSubscribe", "time"}},
          {"supportedEncodings", {"cdr", "json"}},
          {"metadata", {{"mode", fake ? "fake" : "robot"}, {"time", fake ? "simulated" : "wall"}}},
          {"sessionId", session_id}};
}

nlohmann::json advertise_all() {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : channels()) {
    nlohmann::json ch{{"id", static_cast<std::uint32_t>(c.id)}, {"topic", c.topic}, {"schemaName", c.schema_name}};
    ch["encoding"] = "cdr";
    ch["schemaEncoding"] = "ros2msg";
    ch["schema"] = std::string(ros2msg::schema_text(c.schema_name));
    list.push_back(std::move(ch));
  }
  return {{"op", "advertise"}, {"channels", std::move(list)}};
}

nlohmann::json status_msg(int level, const std::string& message) {
  return {{"op", "status"}, {"level", level}, {"message", message}};
}

std::shared_ptr<const Bytes> diagnostics_payload(const nlohmann::json& status, std::uint64_t log_ns) {
  auto b = std::make_shared<Bytes>();
  encode_diagnostics(status, log_ns, *b);
  return b;
}

std::shared_ptr<const Bytes> text_payload(const nlohmann::json& j) {
  const std::string s = j.dump();
  return std::make_shared<const Bytes>(s.begin(), s.end());
}

std::array<std::uint8_t, 13> message_header(std::uint32_t subscription, std::uint64_t log_time_ns) {
  std::array<std::uint8_t, 13> h{};
  h[0] = 0x01;
  put_le(h.data() + 1, subscription);
  put_le(h.data() + 5, log_time_ns);
  return h;
}

std::array<std::uint8_t, 9> time_frame(std::uint64_t ns) {
  std::array<std::uint8_t, 9> h{};
  h[0] = 0x02;
  put_le(h.data() + 1, ns);
  return h;
}

bool ClientQueue::push(Outgoing m) {
  auto over_soft = [&] { return q_.size() + 1 > soft_msgs_ || bytes_ + m.bytes() > soft_bytes_; };
  while (over_soft()) {
    std::size_t i = 0;
    while (i < q_.size() && !q_[i].big) ++i;
    if (i == q_.size()) break;  // nothing droppable queued
    bytes_ -= q_[i].bytes();
    q_.erase(q_.begin() + static_cast<std::ptrdiff_t>(i));
    ++dropped_;
  }
  if (over_soft() && m.big) {  // only small frames queued: the new big one goes
    ++dropped_;
    return true;
  }
  if (q_.size() + 1 > hard_msgs_ || bytes_ + m.bytes() > hard_bytes_) return false;
  bytes_ += m.bytes();
  max_bytes_ = std::max(max_bytes_, bytes_);
  q_.push_back(std::move(m));
  return true;
}

Outgoing ClientQueue::take() {
  Outgoing m = std::move(q_.front());
  q_.pop_front();
  writing_ = true;
  in_flight_bytes_ = m.bytes();
  return m;
}

void ClientQueue::done() {
  if (!writing_) return;
  bytes_ -= in_flight_bytes_;
  in_flight_bytes_ = 0;
  writing_ = false;
}

nlohmann::json parameters_from_get(const nlohmann::json& get_result, const std::vector<std::string>& names) {
  nlohmann::json out = nlohmann::json::array();
  const auto live = get_result.find("live");
  if (live == get_result.end() || !live->is_object()) return out;
  auto one = [&](const std::string& k, const nlohmann::json& v) {
    nlohmann::json p{{"name", k}, {"value", v}};
    if (v.is_number_float()) p["type"] = "float64";
    out.push_back(std::move(p));
  };
  if (names.empty()) {
    for (auto it = live->begin(); it != live->end(); ++it) one(it.key(), it.value());
  } else {
    for (const auto& n : names) {
      const auto it = live->find(n);
      if (it != live->end()) one(n, *it);
    }
  }
  return out;
}

std::string set_request(const nlohmann::json& parameter) {
  if (!parameter.is_object() || !parameter.contains("name") || !parameter["name"].is_string())
    throw std::invalid_argument("a parameter needs a name");
  const auto v = parameter.find("value");
  if (v == parameter.end() || v->is_null()) throw std::invalid_argument("parameter " + parameter["name"].get<std::string>() + ": no value (parameters cannot be deleted)");
  return nlohmann::json{{"op", "set"}, {"key", parameter["name"]}, {"value", *v}}.dump();
}

bool accepts_publish(const std::string& topic, const std::string& schema_name, const std::string& encoding) {
  const bool point = schema_name == "geometry_msgs/msg/PointStamped" || schema_name == "geometry_msgs/PointStamped";
  return (topic == "/look_at" || topic == "/clicked_point") && point && (encoding == "cdr" || encoding == "json");
}

std::string look_at_request(const std::string& encoding, const std::uint8_t* data, std::size_t size) {
  ros2msg::PointStamped p;
  if (encoding == "cdr") {
    try {
      ros2msg::decode(data, size, p);
    } catch (const cdr::Error& e) {
      throw std::invalid_argument(std::string("look_at: bad CDR PointStamped: ") + e.what());
    }
  } else if (encoding == "json") {
    const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("point") || !j["point"].is_object())
      throw std::invalid_argument("look_at: expected a JSON PointStamped {header, point: {x, y, z}}");
    const auto& pt = j["point"];
    for (const char* k : {"x", "y", "z"})
      if (!pt.contains(k) || !pt[k].is_number()) throw std::invalid_argument(std::string("look_at: point.") + k + " is not a number");
    p.point = {pt["x"].get<double>(), pt["y"].get<double>(), pt["z"].get<double>()};
    if (j.contains("header") && j["header"].is_object() && j["header"].contains("frame_id") &&
        j["header"]["frame_id"].is_string())
      p.header.frame_id = j["header"]["frame_id"].get<std::string>();
  } else {
    throw std::invalid_argument("look_at: encoding " + encoding + " (cdr or json)");
  }
  std::string frame;
  if (p.header.frame_id.empty() || p.header.frame_id == "odom") frame = "odom";
  else if (p.header.frame_id == "base_link" || p.header.frame_id == "base") frame = "base";
  else throw std::invalid_argument("look_at: frame '" + p.header.frame_id + "' (odom or base_link)");
  return nlohmann::json{{"op", "look_at"}, {"point", {p.point.x, p.point.y, p.point.z}}, {"frame", frame}}.dump();
}

}  // namespace att::daemon::foxglove
