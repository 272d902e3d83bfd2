// The socket-free parts of the Foxglove live view: frames, channel table, a client's
// bounded queue, parameters and look-at requests, the config flag.
#include "daemon/sinks/foxglove_protocol.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "daemon/sinks/foxglove_client.hpp"
#include "daemon/sinks/foxglove_config.hpp"
#include "drivers/ros2msg/messages.hpp"

namespace {

using namespace att::daemon;
using namespace att::daemon::foxglove;
using json = nlohmann::json;

Outgoing frame(std::size_t bytes, bool big) {
  Outgoing m;
  m.binary = true;
  m.big = big;
  m.payload = std::make_shared<const Bytes>(bytes, 0);
  return m;
}

TEST(Foxglove, BinaryFramesAreLittleEndianAsTheSpecSays) {
  const auto h = message_header(0x01020304u, 0x1122334455667788ull);
  EXPECT_EQ(h[0], 0x01);
  EXPECT_EQ(h[1], 0x04);
  EXPECT_EQ(h[4], 0x01);
  EXPECT_EQ(h[5], 0x88);
  EXPECT_EQ(h[12], 0x11);
  const auto t = time_frame(1000000001ull);
  EXPECT_EQ(t[0], 0x02);
  std::uint64_t back = 0;
  std::memcpy(&back, t.data() + 1, 8);
  EXPECT_EQ(back, 1000000001ull);
}

TEST(Foxglove, EveryCdrChannelHasItsRos2msgSchema) {
  const json a = advertise_all();
  ASSERT_EQ(a["channels"].size(), kChannels);
  std::set<std::string> topics;
  for (const auto& c : a["channels"]) {
    topics.insert(c["topic"].get<std::string>());
    EXPECT_EQ(c["encoding"], "cdr") << c["topic"];
    EXPECT_EQ(c["schemaEncoding"], "ros2msg");
    EXPECT_FALSE(c["schema"].get<std::string>().empty()) << c["schemaName"];
    if (c["topic"] == "/diagnostics") {
      EXPECT_EQ(c["schemaName"], "diagnostic_msgs/msg/DiagnosticArray");
    }
    EXPECT_EQ(channel(c["id"].get<std::uint32_t>())->topic, c["topic"].get<std::string>());
  }
  EXPECT_EQ(topics.size(), kChannels) << "topics are unique";
  EXPECT_EQ(channel(0), nullptr);
  EXPECT_EQ(channel(kChannels + 1), nullptr);
  const json info = server_info("abc", true);
  EXPECT_EQ(info["sessionId"], "abc");
  EXPECT_NE(std::find(info["capabilities"].begin(), info["capabilities"].end(), "time"), info["capabilities"].end());
}

TEST(Foxglove, AClientQueueDropsTheOldestBigFrameFirst) {
  ClientQueue q(4, 1000, 4000);
  ASSERT_TRUE(q.push(frame(100, true)));   // a
  ASSERT_TRUE(q.push(frame(10, false)));   // small
  ASSERT_TRUE(q.push(frame(200, true)));   // b
  ASSERT_TRUE(q.push(frame(300, true)));   // c
  EXPECT_EQ(q.size(), 4u);
  ASSERT_TRUE(q.push(frame(400, true)));   // over 4 messages: a goes
  EXPECT_EQ(q.size(), 4u);
  EXPECT_EQ(q.dropped(), 1u);
  EXPECT_EQ(q.bytes(), 10u + 200 + 300 + 400);
  // the small frame is now first and is never dropped
  Outgoing w = q.take();
  EXPECT_EQ(w.payload->size(), 10u);
  EXPECT_TRUE(q.in_flight());
  EXPECT_FALSE(q.ready()) << "one write at a time";
  EXPECT_EQ(q.bytes(), 910u) << "in-flight bytes count until done()";
  ASSERT_TRUE(q.push(frame(150, true)));  // bytes 1060 > 1000: b goes
  EXPECT_EQ(q.dropped(), 2u);
  q.done();
  EXPECT_EQ(q.bytes(), 300u + 400 + 150);
  EXPECT_EQ(q.take().payload->size(), 300u);
}

TEST(Foxglove, AClientThatStopsReadingHitsTheHardLimit) {
  ClientQueue q(8, 1000, 2000);
  int accepted = 0;
  bool refused = false;
  for (int i = 0; i < 1000 && !refused; ++i) {
    if (q.push(frame(50, false))) ++accepted;
    else refused = true;
  }
  EXPECT_TRUE(refused) << "small frames cannot be dropped: over the hard limit the client is cut off";
  EXPECT_LE(q.bytes(), 2000u);
  EXPECT_EQ(accepted, 40);
  // big frames are dropped instead of piling up
  ClientQueue b(8, 1000, 2000);
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(b.push(frame(300, true)));
  EXPECT_LE(b.bytes(), 1000u);
  EXPECT_GT(b.dropped(), 990u);
}

TEST(Foxglove, ParametersComeFromTheSocketsGet) {
  const json get{{"live", {{"gaze.weights.angle", 1.5}, {"daemon.log_level", "info"}, {"gaze.dwell_s", 2}}},
                 {"keys", json::array()}};
  const json all = parameters_from_get(get, {});
  ASSERT_EQ(all.size(), 3u);
  const json some = parameters_from_get(get, {"gaze.weights.angle", "no.such.key"});
  ASSERT_EQ(some.size(), 1u);
  EXPECT_EQ(some[0]["name"], "gaze.weights.angle");
  EXPECT_EQ(some[0]["value"], 1.5);
  EXPECT_EQ(some[0]["type"], "float64");
  EXPECT_EQ(json::parse(set_request({{"name", "gaze.dwell_s"}, {"value", 3}})),
            json({{"op", "set"}, {"key", "gaze.dwell_s"}, {"value", 3}}));
  EXPECT_THROW(set_request({{"name", "gaze.dwell_s"}}), std::invalid_argument);
  EXPECT_THROW(set_request({{"value", 3}}), std::invalid_argument);
}

TEST(Foxglove, LookAtFromAPublishedPointStamped) {
  EXPECT_TRUE(accepts_publish("/look_at", "geometry_msgs/msg/PointStamped", "cdr"));
  EXPECT_TRUE(accepts_publish("/clicked_point", "geometry_msgs/msg/PointStamped", "json"));
  EXPECT_FALSE(accepts_publish("/cmd_vel", "geometry_msgs/msg/Twist", "cdr"));
  EXPECT_FALSE(accepts_publish("/look_at", "geometry_msgs/msg/PointStamped", "protobuf"));
  att::ros2msg::PointStamped p;
  p.header.frame_id = "base_link";
  p.point = {2, 1, 1.5};
  std::vector<std::uint8_t> b;
  att::ros2msg::encode(p, b);
  EXPECT_EQ(json::parse(look_at_request("cdr", b.data(), b.size())),
            json({{"op", "look_at"}, {"point", {2.0, 1.0, 1.5}}, {"frame", "base"}}));
  const std::string j = R"({"header":{"frame_id":"odom"},"point":{"x":1,"y":-2,"z":0.5}})";
  EXPECT_EQ(json::parse(look_at_request("json", reinterpret_cast<const std::uint8_t*>(j.data()), j.size()))["frame"], "odom");
  EXPECT_THROW(look_at_request("cdr", b.data(), 3), std::invalid_argument);
  const std::string bad = R"({"point":{"x":"a","y":0,"z":0}})";
  EXPECT_THROW(look_at_request("json", reinterpret_cast<const std::uint8_t*>(bad.data()), bad.size()), std::invalid_argument);
  p.header.frame_id = "map";
  att::ros2msg::encode(p, b);
  EXPECT_THROW(look_at_request("cdr", b.data(), b.size()), std::invalid_argument);
}

TEST(Foxglove, AClientsSubscriptionsAdvertisementsAndLookAt) {
  std::vector<std::string> lines;  // what reached the command socket
  ClientOps ops([&lines](const std::string& l, std::function<void(json)> reply) {
    lines.push_back(l);
    reply({{"id", nullptr}, {"ok", true}, {"result", json::object()}});
    return true;
  });
  std::vector<json> sent;
  int published = 0;
  ClientState c;
  const ClientState::Hooks h{ops, [&sent](const json& j) { sent.push_back(j); }, [](const json&) {}, [&published] { ++published; }};
  c.on_text(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1},{"id":8,"channelId":1},{"id":9,"channelId":99}]})", h);
  EXPECT_TRUE(c.subscribed(Ch::kScanLow));
  EXPECT_EQ(c.subscriptions(Ch::kScanLow), (std::vector<std::uint32_t>{7, 8}));
  ASSERT_EQ(sent.size(), 1u) << "channel 99 does not exist";
  EXPECT_EQ(sent[0]["level"], 1);
  c.on_text(R"({"op":"unsubscribe","subscriptionIds":[7,8]})", h);
  EXPECT_FALSE(c.subscribed(Ch::kScanLow));
  sent.clear();
  c.on_text(R"({"op":"advertise","channels":[{"id":3,"topic":"/cmd_vel","encoding":"cdr","schemaName":"geometry_msgs/msg/Twist"},
                                             {"id":4,"topic":"/look_at","encoding":"json","schemaName":"geometry_msgs/msg/PointStamped"}]})", h);
  ASSERT_EQ(sent.size(), 1u) << "only /look_at is accepted";
  const std::string point = R"({"header":{"frame_id":"odom"},"point":{"x":1,"y":2,"z":1}})";
  std::vector<std::uint8_t> frame{0x01, 4, 0, 0, 0};
  frame.insert(frame.end(), point.begin(), point.end());
  c.on_binary(frame.data(), frame.size(), h);
  EXPECT_EQ(published, 1);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(json::parse(lines[0])["op"], "look_at");
  frame[1] = 3;  // the refused channel
  sent.clear();
  c.on_binary(frame.data(), frame.size(), h);
  EXPECT_EQ(lines.size(), 1u);
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0]["level"], 2);
  sent.clear();
  c.on_text("[1,2]", h);
  c.on_text(R"({"op":"subscribe","subscriptions":"x"})", h);
  EXPECT_EQ(sent.size(), 2u) << "bad frames become error status messages";
}

TEST(Foxglove, TheListenFlag) {
  FoxgloveParams p;
  apply_listen_flag("127.0.0.1:9000", p);
  EXPECT_TRUE(p.enabled);
  EXPECT_EQ(p.port, 9000);
  apply_listen_flag("0.0.0.0:0", p);
  EXPECT_EQ(p.address, "0.0.0.0");
  EXPECT_EQ(p.port, 0);
  apply_listen_flag("8765", p);
  EXPECT_EQ(p.address, "0.0.0.0");
  EXPECT_EQ(p.port, 8765);
  apply_listen_flag("localhost:8766", p);  // no name lookup: localhost is 127.0.0.1
  EXPECT_EQ(p.address, "127.0.0.1");
  EXPECT_EQ(p.port, 8766);
  for (const char* bad : {"", "example.org:80", "localhost.:80", "1.2.3.4:", "1.2.3.4:70000", "1.2.3.4:8a", ":-1"})
    EXPECT_THROW(apply_listen_flag(bad, p), std::invalid_argument) << bad;
}

}  // namespace
