// A sample with an empty payload (a DATA submessage without serialized data) from a Fast
// DDS peer: why the daemon cannot count it (docs/ros2.md, "What is read"). Cyclone DDS
// 0.10 drops it in its receive path (remote_make_sample in q_receive.c: "write without
// proper payload") before any reader, deserialiser or log sink sees it; the only trace of
// it is a line in its *trace* category (DDS_CTRACE), which is off unless Tracing asks for
// "trace" (every RTPS message then). This test turns that category on in its own
// participant to show the drop happens there, and checks that a short sample next to it
// is counted by the log sink (dds::deserialization_failures) while the empty one is not.
// If a Cyclone version starts reporting it, this test fails: count it then.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "drivers/dds/dds.hpp"
#include "ros2_types.h"
#include "tests/dds/fastcdr_encode.hpp"
#include "tests/dds/fastdds_peer.hpp"
#include "tests/dds/only_loopback.hpp"

namespace att {
namespace {

using namespace std::chrono_literals;
using testing::FastDdsPeer;
using testing::PeerQos;

constexpr int kDomain = 27;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(DdsEmptyPayload, CycloneDropsItBeforeAnyReaderOrLogSinkAndOnlyTracesIt) {
  const std::string others = testing::non_loopback_interfaces();
  ASSERT_TRUE(others.empty()) << "network interfaces besides lo: " << others << "-- run through tests/dds/netns.sh";
  const std::string base = "/tmp/att-dds-empty-" + std::to_string(::getpid());
  const std::string xml = base + ".xml", trace = base + ".trace";
  {
    // the shipped loopback profile plus Cyclone's trace category into a file
    std::string cfg = slurp(testing::loopback_config());
    const auto at = cfg.find("</Domain>");
    ASSERT_NE(at, std::string::npos);
    cfg.insert(at, "<Tracing><Category>trace</Category><OutputFile>" + trace + "</OutputFile></Tracing>\n");
    std::ofstream(xml) << cfg;
  }
  dds::ParticipantOptions o;
  o.domain = kDomain;
  o.config_file = xml;
  auto pp = dds::shared_participant(o);  // installs the log sink that counts deserialisation failures
  const dds_entity_t rd = pp->reader("rt/empty_payload", &geometry_msgs_msg_dds__PointStamped__desc,
                                     "geometry_msgs/msg/PointStamped", dds::Qos::kDefault);
  FastDdsPeer peer(kDomain, std::string(ATT_SOURCE_ROOT) + "/config/dds/fastdds-loopback.xml");
  const int w = peer.advertise("rt/empty_payload", "geometry_msgs::msg::dds_::PointStamped_", PeerQos::kDefault);
  for (int i = 0; i < 200 && (peer.matched_readers(w) < 1 || dds::matched_writers(rd) < 1); ++i)
    std::this_thread::sleep_for(50ms);
  ASSERT_EQ(peer.matched_readers(w), 1);
  ASSERT_EQ(dds::matched_writers(rd), 1);

  testing::Enc good;
  good.header({1, 2}, "odom") << 1.0 << 2.0 << 3.0;
  const auto bytes = good.bytes();
  EXPECT_TRUE(peer.write(w, {}));                                                   // empty
  EXPECT_TRUE(peer.write(w, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 10)));  // short
  EXPECT_TRUE(peer.write(w, bytes));                                                // good

  int valid = 0, invalid = 0;
  for (int i = 0; i < 200 && valid == 0; ++i) {
    void* samples[4] = {};
    dds_sample_info_t info[4];
    const int n = dds_take(rd, samples, info, 4, 4);
    for (int k = 0; k < n; ++k) (info[k].valid_data ? valid : invalid)++;
    if (n > 0) dds_return_loan(rd, samples, n);
    if (valid == 0) std::this_thread::sleep_for(25ms);
  }
  EXPECT_EQ(valid, 1) << "the good sample arrives";
  EXPECT_EQ(invalid, 0) << "no invalid-data sample (dispose/unregister) for the empty one either";
  std::this_thread::sleep_for(200ms);  // the trace file is written by the receive thread
  std::string why;
  EXPECT_EQ(dds::deserialization_failures("rt/empty_payload", &why), 1u)
      << "the short sample is counted from the log warning, the empty one is not (" << why << ")";
  const std::string t = slurp(trace);
  EXPECT_NE(t.find("write without proper payload"), std::string::npos)
      << "Cyclone no longer drops an empty payload where (and how quietly) it did: see docs/ros2.md";
  EXPECT_EQ(dds::samples_lost(rd), 0);
  EXPECT_EQ(dds::samples_rejected(rd), 0);
  std::remove(xml.c_str());
  std::remove(trace.c_str());
}

}  // namespace
}  // namespace att
