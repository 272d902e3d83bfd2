#pragma once
// What the live view sends, without the WebSocket (foxglove_sink.cpp does the I/O): the
// output stream's samples, events, tracks, odometry and joints turned into the channels'
// CDR messages (drivers/ros2msg/convert.*, the scene of scene.*), with the channels'
// rate limits; and the latency figures of the sensor channels.
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/output.hpp"
#include "daemon/sinks/foxglove_config.hpp"
#include "daemon/sinks/foxglove_protocol.hpp"
#include "daemon/sinks/scene.hpp"

namespace att::daemon::foxglove {

/// Delays of one channel (ms), the last 4096.
struct LatencyRing {
  std::vector<float> ms;
  std::size_t next = 0;
  std::uint64_t n = 0;
  void add(float v);
  nlohmann::json summary() const;
};

class Feed {
 public:
  /// Is anyone subscribed to this channel (nothing is encoded for a channel nobody reads)?
  using Wanted = std::function<bool(Ch)>;
  /// One encoded message; `latency`: a sensor frame whose age the sink records.
  using Publish = std::function<void(Ch, const std::shared_ptr<const Bytes>&, hal::Time stamp, bool latency)>;

  Feed(const hal::RobotGeometry& g, const FoxgloveParams& p, bool fake) : geometry_(g), p_(p), fake_(fake) {}
  void attach(SinkPort& port, hal::Time origin);
  /// The port's doorbell rang: events and samples.
  void on_bell(const Wanted& wanted, const Publish& publish);
  /// The latest-value topics (tracks, odometry, joints) and the gesture markers' expiry.
  void tick(hal::Time now, const Wanted& wanted, const Publish& publish);
  std::uint64_t log_ns(hal::Time t) const;
  /// The steady-clock time (ns) of log time 0.
  std::int64_t log_time_zero_steady_ns() const;
  nlohmann::json upstream() const;
  std::uint64_t encode_errors() const { return encode_errors_; }

 private:
  template <class Msg>
  void send(const Publish& publish, Ch c, const Msg& m, hal::Time stamp, bool latency) {
    auto payload = std::make_shared<Bytes>();
    ros2msg::encode(m, *payload);
    publish(c, payload, stamp, latency);
  }
  void upstream(Ch c, hal::Time stamp, hal::Time published);

  hal::RobotGeometry geometry_;
  FoxgloveParams p_;
  bool fake_;
  SinkPort* port_ = nullptr;
  hal::Time origin_{};
  std::unique_ptr<SceneBuilder> scene_;
  hal::Time next_cloud_{}, next_image_{}, next_tf_{}, next_markers_{};
  bool tracks_dirty_ = false, tf_dirty_ = false;
  std::uint64_t encode_errors_ = 0;
  std::array<LatencyRing, kChannels + 1> upstream_{};  ///< sample stamp -> published to the output stream
};

/// What a client asks of the daemon (parameters, look_at), sent as the command socket's
/// requests through the request channel (daemon/requests.hpp): the same validation.
class ClientOps {
 public:
  /// Submits one request line; the reply arrives later on the sink's thread. false: the
  /// channel is full.
  using Request = std::function<bool(const std::string& line, std::function<void(nlohmann::json)> reply)>;
  /// Sends to the asking client if it is still connected.
  using Send = std::function<void(const nlohmann::json&)>;
  explicit ClientOps(Request r) : request_(std::move(r)) {}
  void get_parameters(std::vector<std::string> names, nlohmann::json id, Send send);
  /// One `set` per parameter, in order, then the values as they are; `updated` gets every
  /// live parameter afterwards (for the subscribers).
  void set_parameters(const nlohmann::json& params, nlohmann::json id, Send send,
                      std::function<void(const nlohmann::json&)> updated);
  void look_at(const std::string& line, Send send);
  /// The parameters whose value differs from the previous call's (none on the first).
  nlohmann::json changed(const nlohmann::json& values);

 private:
  Request request_;
  nlohmann::json last_;
};

}  // namespace att::daemon::foxglove
