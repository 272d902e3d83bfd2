#pragma once
// The pieces of the Foxglove WebSocket protocol (foxglove.websocket.v1, the subprotocol
// Foxglove and Lichtblick offer) that do not touch a socket, so they are tested without
// one: the channel table, the JSON and binary frames, a client's bounded send queue, the
// parameter and look-at translations to the command socket's requests
// (daemon/requests.hpp). The WebSocket I/O is in foxglove_sink.cpp (Boost.Beast, one TU).
//
// Frames the server sends:
//   text   {"op":"serverInfo","name","capabilities","supportedEncodings","metadata","sessionId"}
//          {"op":"advertise","channels":[{id,topic,encoding,schemaName,schema,schemaEncoding}]}
//          {"op":"status","level":0|1|2,"message"}   {"op":"parameterValues","parameters","id"}
//   binary 0x01 message data: u32 subscription id, u64 log time (ns), payload (CDR / JSON)
//          0x02 time: u64 ns (capability `time`: the simulated time in fake mode)
// Frames a client sends: subscribe / unsubscribe, advertise / unadvertise (clientPublish),
// getParameters / setParameters / (un)subscribeParameterUpdates; binary 0x01 client
// message data (u32 client channel id, payload).
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace att::daemon::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// The server's channels (ids fixed: a client may keep them across reconnects of one run).
enum class Ch : std::uint32_t {
  kScanLow = 1, kScanHigh, kCloud, kImage, kTf, kPersons, kGestures, kEvents, kDiagnostics, kJoints, kOdom, kCount
};
inline constexpr std::size_t kChannels = static_cast<std::size_t>(Ch::kCount) - 1;

struct ChannelDef {
  Ch id;
  const char* topic;
  const char* schema_name;  ///< ROS type ("sensor_msgs/msg/LaserScan"): every channel is cdr with its ros2msg schema
  bool big;                 ///< dropped oldest-first from a client's queue when it falls behind
};
const std::array<ChannelDef, kChannels>& channels();
const ChannelDef* channel(std::uint32_t id);

nlohmann::json server_info(const std::string& session_id, bool fake);
nlohmann::json advertise_all();
nlohmann::json status_msg(int level, const std::string& message);

/// Binary server frames.
std::array<std::uint8_t, 13> message_header(std::uint32_t subscription, std::uint64_t log_time_ns);
std::array<std::uint8_t, 9> time_frame(std::uint64_t ns);

/// One frame waiting to be written to one client: an optional per-client header (the
/// message-data prefix with this client's subscription id) and a payload shared by every
/// client that gets it.
using Bytes = std::vector<std::uint8_t>;
std::shared_ptr<const Bytes> text_payload(const nlohmann::json& j);
/// /diagnostics: the `status` result as diagnostic_msgs/DiagnosticArray in CDR (daemon/sinks/diagnostics.hpp),
/// header stamp `log_ns`.
std::shared_ptr<const Bytes> diagnostics_payload(const nlohmann::json& status, std::uint64_t log_ns);

struct Outgoing {
  bool binary = false;
  bool big = false;
  std::array<std::uint8_t, 13> header{};
  std::size_t header_len = 0;
  std::shared_ptr<const Bytes> payload;
  std::int64_t stamp_ns = 0;  ///< steady-clock time of the sample (0: none), for the latency figures
  std::uint8_t channel = 0;   ///< Ch of a message-data frame (0: other frames)
  std::size_t bytes() const { return header_len + (payload ? payload->size() : 0); }
};

/// A client's send queue. Over the soft limits (messages or bytes) the oldest queued
/// big-channel frame is dropped, counted; over the hard limits (what is left cannot be
/// dropped: the client is not reading) push() says so and the caller closes the
/// connection. The frame being written has left the queue (take()) but its bytes count
/// until done().
class ClientQueue {
 public:
  ClientQueue(std::size_t soft_messages, std::size_t soft_bytes, std::size_t hard_bytes)
      : soft_msgs_(soft_messages), soft_bytes_(soft_bytes), hard_bytes_(hard_bytes), hard_msgs_(16 * soft_messages) {}
  /// false: over the hard limit (the frame is not queued).
  bool push(Outgoing m);
  /// A frame to write and none being written.
  bool ready() const { return !writing_ && !q_.empty(); }
  /// The next frame to write (ready() must be true); it is in flight until done().
  Outgoing take();
  void done();
  bool in_flight() const { return writing_; }
  std::size_t size() const { return q_.size(); }
  std::size_t bytes() const { return bytes_; }
  std::uint64_t dropped() const { return dropped_; }
  std::size_t max_bytes_seen() const { return max_bytes_; }

 private:
  std::size_t soft_msgs_, soft_bytes_, hard_bytes_, hard_msgs_;
  std::deque<Outgoing> q_;
  std::size_t bytes_ = 0, max_bytes_ = 0, in_flight_bytes_ = 0;
  bool writing_ = false;
  std::uint64_t dropped_ = 0;
};

// ---- parameters (capabilities parameters, parametersSubscribe) ----
/// Foxglove parameters from the result of the socket's `get` (its "live" map): the names
/// asked for (all live keys when `names` is empty; unknown names are left out).
nlohmann::json parameters_from_get(const nlohmann::json& get_result, const std::vector<std::string>& names);
/// The socket request that sets one Foxglove parameter ({"op":"set","key","value"}).
std::string set_request(const nlohmann::json& parameter);

// ---- the look-at command (capability clientPublish) ----
/// Topics a client may publish on: geometry_msgs/msg/PointStamped on /look_at or
/// /clicked_point (what the 3D panel's "publish point" tool sends), cdr or json.
bool accepts_publish(const std::string& topic, const std::string& schema_name, const std::string& encoding);
/// The socket's look_at request for one published PointStamped; throws
/// std::invalid_argument (bad CDR / JSON, a frame other than odom or base_link).
std::string look_at_request(const std::string& encoding, const std::uint8_t* data, std::size_t size);

}  // namespace att::daemon::foxglove
