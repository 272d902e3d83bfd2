// One Foxglove client's protocol state and the handling of its frames (foxglove_client.hpp).
#include "daemon/sinks/foxglove_client.hpp"

#include <algorithm>
#include <cstring>

namespace att::daemon::foxglove {

using json = nlohmann::json;

void ClientState::on_text(const std::string& s, const Hooks& h) {
  const json j = json::parse(s, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
    h.send(status_msg(2, "attentiond: not a JSON object with an \"op\""));
    return;
  }
  const std::string op = j["op"].get<std::string>();
  try {
    if (op == "subscribe") {
      for (const auto& sub : j.at("subscriptions")) {
        const auto sid = sub.at("id").get<std::uint32_t>();
        const auto cid = sub.at("channelId").get<std::uint32_t>();
        if (!channel(cid)) {
          h.send(status_msg(1, "attentiond: no channel " + std::to_string(cid)));
          continue;
        }
        if (sub_channel_.count(sid)) continue;
        sub_channel_[sid] = static_cast<Ch>(cid);
        subs_[cid].push_back(sid);
      }
    } else if (op == "unsubscribe") {
      for (const auto& v : j.at("subscriptionIds")) {
        const auto sid = v.get<std::uint32_t>();
        const auto it = sub_channel_.find(sid);
        if (it == sub_channel_.end()) continue;
        auto& list = subs_[static_cast<std::size_t>(it->second)];
        list.erase(std::remove(list.begin(), list.end(), sid), list.end());
        sub_channel_.erase(it);
      }
    } else if (op == "advertise") {
      for (const auto& c : j.at("channels")) {
        ClientChannel cc{c.at("topic").get<std::string>(), c.at("encoding").get<std::string>(),
                         c.at("schemaName").get<std::string>()};
        if (!accepts_publish(cc.topic, cc.schema, cc.encoding)) {
          h.send(status_msg(1, "attentiond: publishing on " + cc.topic + " (" + cc.schema + ", " + cc.encoding +
                                      ") is not accepted; /look_at or /clicked_point geometry_msgs/msg/PointStamped (cdr or json) is"));
          continue;
        }
        client_channels_[c.at("id").get<std::uint32_t>()] = std::move(cc);
      }
    } else if (op == "unadvertise") {
      for (const auto& v : j.at("channelIds")) client_channels_.erase(v.get<std::uint32_t>());
    } else if (op == "getParameters") {
      h.ops.get_parameters(j.at("parameterNames").get<std::vector<std::string>>(), j.value("id", json()), h.send);
    } else if (op == "setParameters") {
      h.ops.set_parameters(j.at("parameters"), j.value("id", json()), h.send, h.params_updated);
    } else if (op == "subscribeParameterUpdates") {
      for (const auto& n : j.at("parameterNames")) param_subs_.insert(n.get<std::string>());
    } else if (op == "unsubscribeParameterUpdates") {
      for (const auto& n : j.at("parameterNames")) param_subs_.erase(n.get<std::string>());
    } else {
      h.send(status_msg(1, "attentiond: operation " + op + " is not supported"));
    }
  } catch (const json::exception& e) {
    h.send(status_msg(2, "attentiond: " + op + ": " + e.what()));
  }
}

void ClientState::on_binary(const std::uint8_t* p, std::size_t n, const Hooks& h) {
  if (n < 5 || p[0] != 0x01) {
    h.send(status_msg(2, "attentiond: binary frames are client message data (opcode 1, channel id, payload) only"));
    return;
  }
  std::uint32_t cid = 0;
  std::memcpy(&cid, p + 1, 4);
  const auto it = client_channels_.find(cid);
  if (it == client_channels_.end()) {
    h.send(status_msg(2, "attentiond: message on channel " + std::to_string(cid) + " that was not advertised"));
    return;
  }
  try {
    const std::string line = look_at_request(it->second.encoding, p + 5, n - 5);
    h.published();
    h.ops.look_at(line, h.send);
  } catch (const std::exception& e) {
    h.send(status_msg(2, std::string("attentiond: ") + e.what()));
  }
}

}  // namespace att::daemon::foxglove
