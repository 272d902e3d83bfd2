#pragma once
// One Foxglove client's side of the protocol without its socket: what it subscribed to,
// the channels it advertised for publishing, the parameters it follows, and the handling
// of every frame it sends (docs/liveview.md). The session in foxglove_sink.cpp owns one
// and does the I/O; replies go out through Hooks::send.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/sinks/foxglove_feed.hpp"
#include "daemon/sinks/foxglove_protocol.hpp"

namespace att::daemon::foxglove {

class ClientState {
 public:
  struct Hooks {
    ClientOps& ops;                                            ///< parameters and look_at through the socket's ops
    ClientOps::Send send;                                      ///< to this client while it is connected
    std::function<void(const nlohmann::json&)> params_updated; ///< every live parameter after a set
    std::function<void()> published;                           ///< a client message was accepted
  };

  /// A text frame (subscribe, advertise, parameters, ...); errors become status messages.
  void on_text(const std::string& s, const Hooks& h);
  /// A binary frame: client message data on an advertised channel (a look-at point).
  void on_binary(const std::uint8_t* p, std::size_t n, const Hooks& h);

  bool subscribed(Ch c) const { return !subs_[static_cast<std::size_t>(c)].empty(); }
  /// This client's subscription ids to channel c.
  const std::vector<std::uint32_t>& subscriptions(Ch c) const { return subs_[static_cast<std::size_t>(c)]; }
  const std::set<std::string>& param_subscriptions() const { return param_subs_; }

 private:
  struct ClientChannel {
    std::string topic, encoding, schema;
  };
  std::array<std::vector<std::uint32_t>, kChannels + 1> subs_{};  // channel -> subscription ids
  std::map<std::uint32_t, Ch> sub_channel_;                       // subscription id -> channel
  std::map<std::uint32_t, ClientChannel> client_channels_;
  std::set<std::string> param_subs_;
};

}  // namespace att::daemon::foxglove
