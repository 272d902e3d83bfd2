#include "daemon/sinks/diagnostics.hpp"

#include <gtest/gtest.h>

namespace att::daemon {
namespace {

using json = nlohmann::json;

const json kStatus = json::parse(R"({"drivers": {
  "laser_low": {"driver": "hokuyo", "health": "ok", "reason": "", "rate_hz": 40.0, "samples": 812},
  "tof": {"driver": "sim", "health": "degraded", "reason": "stale 0.4 s", "samples": 3},
  "colour": {"driver": "uvc", "health": "failed", "reason": "no device"},
  "joints": {"driver": "none", "health": "off"}}, "threads": {}, "persons": 2})");

TEST(Diagnostics, OneStatusPerDeviceWithItsHealthAsLevel) {
  ros2msg::DiagnosticArray a;
  ASSERT_TRUE(diagnostics_from_status(kStatus, a));
  ASSERT_EQ(a.status.size(), 4u);
  std::map<std::string, const ros2msg::DiagnosticStatus*> by;
  for (const auto& s : a.status) by[s.name] = &s;
  ASSERT_TRUE(by.count("attentiond: laser_low"));
  const auto& low = *by["attentiond: laser_low"];
  EXPECT_EQ(low.level, ros2msg::DiagnosticStatus::OK);
  EXPECT_EQ(low.message, "ok");
  EXPECT_EQ(low.hardware_id, "hokuyo");
  std::map<std::string, std::string> kv;
  for (const auto& v : low.values) kv[v.key] = v.value;
  EXPECT_EQ(kv["rate_hz"], "40.0");
  EXPECT_EQ(kv["samples"], "812");
  EXPECT_EQ(kv["health"], "ok");
  EXPECT_EQ(by["attentiond: tof"]->level, ros2msg::DiagnosticStatus::WARN);
  EXPECT_EQ(by["attentiond: tof"]->message, "degraded: stale 0.4 s");
  EXPECT_EQ(by["attentiond: colour"]->level, ros2msg::DiagnosticStatus::ERROR);
  EXPECT_EQ(by["attentiond: joints"]->level, ros2msg::DiagnosticStatus::STALE);
}

TEST(Diagnostics, AcceptsTheWholeReplyAndRefusesAnythingElse) {
  ros2msg::DiagnosticArray a;
  EXPECT_TRUE(diagnostics_from_status(json{{"ok", true}, {"result", kStatus}}, a));
  EXPECT_EQ(a.status.size(), 4u);
  EXPECT_FALSE(diagnostics_from_status(json{{"ok", false}, {"result", kStatus}}, a));
  EXPECT_TRUE(a.status.empty());
  EXPECT_FALSE(diagnostics_from_status(json{{"threads", json::object()}}, a));
  EXPECT_FALSE(diagnostics_from_status(json::array(), a));
  EXPECT_FALSE(diagnostics_from_status(json{{"drivers", 3}}, a));
}

TEST(Diagnostics, EncodedItDecodesAsDiagnosticArrayWithItsStamp) {
  std::vector<std::uint8_t> b;
  encode_diagnostics(kStatus, 12'500'000'000ull, b);
  ros2msg::DiagnosticArray back;
  ros2msg::decode(b.data(), b.size(), back);
  EXPECT_EQ(back.header.stamp.sec, 12);
  EXPECT_EQ(back.header.stamp.nanosec, 500'000'000u);
  ASSERT_EQ(back.status.size(), 4u);
  ros2msg::DiagnosticArray direct;
  diagnostics_from_status(kStatus, direct);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back.status[i].name, direct.status[i].name);
    EXPECT_EQ(back.status[i].level, direct.status[i].level);
    EXPECT_EQ(back.status[i].values.size(), direct.status[i].values.size());
  }
  encode_diagnostics(json{{"nothing", 1}}, 0, b);  // no drivers: an empty array, still a message
  ros2msg::decode(b.data(), b.size(), back);
  EXPECT_TRUE(back.status.empty());
}

}  // namespace
}  // namespace att::daemon
