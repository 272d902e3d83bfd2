// The DDS layer in one process (two participants on the loopback-only configuration, in
// a network namespace with only `lo`: ctest runs this through tests/dds/netns.sh):
// type hashes, the participant's and endpoints' USER_DATA as a remote reader sees them in
// the built-in topics, QoS, a sample through, and ros_discovery_info in both Gid layouts.
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <string>
#include <thread>

#include "drivers/dds/dds.hpp"
#include "drivers/ros2msg/messages.hpp"
#include "ros2_types.h"
#include "tests/dds/only_loopback.hpp"

namespace {

using namespace att::dds;

class Dds : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string others = att::testing::non_loopback_interfaces();
    ASSERT_TRUE(others.empty()) << "network interfaces besides lo: " << others
                                << "-- run through tests/dds/netns.sh (nothing may leave the machine)";
  }
  ParticipantOptions opts() {
    ParticipantOptions o;
    o.domain = 17;
    o.config_file = att::testing::loopback_config();
    return o;
  }
};

template <class F>
bool wait_for(F f, int ms = 5000) {
  for (int i = 0; i < ms / 10; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return f();
}

TEST(DdsHash, KnownRosTypeHashes) {
  // values from ROS 2 Jazzy's generated type support (rosidl_generator_type_description)
  EXPECT_EQ(type_hash("builtin_interfaces/msg/Time"),
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197");
  EXPECT_EQ(type_hash("std_msgs/msg/Header"),
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01");
  EXPECT_EQ(type_hash("geometry_msgs/msg/Point"),
            "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881");
  EXPECT_EQ(type_hash("no_msgs/msg/None"), "");
  EXPECT_EQ(type_hash("people_msgs/msg/People").size(), 7u + 64u);
}

TEST(DdsHash, Distributions) {
  EXPECT_EQ(parse_distro("humble"), Distro::kHumble);
  EXPECT_EQ(parse_distro("jazzy"), Distro::kJazzy);
  EXPECT_THROW(parse_distro("rolling"), Error);
}

TEST_F(Dds, ABadConfigurationIsAClearError) {
  ParticipantOptions o = opts();
  o.config_file = "/nonexistent/cyclone.xml";
  EXPECT_THROW(Participant p(o), Error);
  o = opts();
  o.domain = 300;
  EXPECT_THROW(Participant p(o), Error);
}

TEST_F(Dds, UserDataQosAndASampleAsAPeerSeesThem) {
  Participant a(opts());
  Participant b(opts());
  const dds_entity_t wr = a.writer("rt/people", &people_msgs_msg_dds__People__desc, "people_msgs/msg/People", Qos::kDefault);
  const dds_entity_t rd = b.reader("rt/people", &people_msgs_msg_dds__People__desc, "people_msgs/msg/People", Qos::kDefault);
  ASSERT_TRUE(wait_for([&] { return matched_readers(wr) == 1; }));

  // the participant's USER_DATA, as b sees it in DCPSParticipant
  const dds_entity_t pr = dds_create_reader(b.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
  const dds_entity_t pubr = dds_create_reader(b.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const Gid ga = a.gid();
  bool enclave = false, typehash = false, reliable = false;
  ASSERT_TRUE(wait_for([&] {
    void* s[8] = {};
    dds_sample_info_t si[8];
    int n = dds_read(pr, s, si, 8, 8);
    for (int i = 0; i < n; ++i) {
      auto* p = static_cast<dds_builtintopic_participant_t*>(s[i]);
      void* ud = nullptr;
      size_t sz = 0;
      if (si[i].valid_data && std::memcmp(p->key.v, ga.data(), 16) == 0 && dds_qget_userdata(p->qos, &ud, &sz)) {
        enclave = std::string(static_cast<char*>(ud), sz) == "enclave=/;";
        dds_free(ud);
      }
    }
    if (n > 0) dds_return_loan(pr, s, n);
    n = dds_read(pubr, s, si, 8, 8);
    for (int i = 0; i < n; ++i) {
      auto* e = static_cast<dds_builtintopic_endpoint_t*>(s[i]);
      void* ud = nullptr;
      size_t sz = 0;
      if (si[i].valid_data && std::string(e->topic_name) == "rt/people") {
        EXPECT_STREQ(e->type_name, "people_msgs::msg::dds_::People_");
        if (dds_qget_userdata(e->qos, &ud, &sz)) {
          typehash = std::string(static_cast<char*>(ud), sz) ==
                     "typehash=" + std::string(type_hash("people_msgs/msg/People")) + ";";
          dds_free(ud);
        }
        dds_reliability_kind_t k;
        dds_duration_t t;
        int32_t depth = 0;
        dds_history_kind_t hk;
        reliable = dds_qget_reliability(e->qos, &k, &t) && k == DDS_RELIABILITY_RELIABLE &&
                   dds_qget_history(e->qos, &hk, &depth) && depth == 10;
      }
    }
    if (n > 0) dds_return_loan(pubr, s, n);
    return enclave && typehash && reliable;
  }));

  people_msgs_msg_dds__Person_ person{};
  person.name = const_cast<char*>("7");
  person.position = {1.5, -2.0, 0.0};
  person.reliability = 0.9;
  people_msgs_msg_dds__People_ msg{};
  msg.header.frame_id = const_cast<char*>("odom");
  msg.header.stamp = {12, 500};
  msg.people = {1, 1, &person, false};
  ASSERT_EQ(dds_write(wr, &msg), DDS_RETCODE_OK);
  void* s[1] = {};
  dds_sample_info_t si[1];
  ASSERT_TRUE(wait_for([&] { return dds_take(rd, s, si, 1, 1) == 1; }));
  auto* got = static_cast<people_msgs_msg_dds__People_*>(s[0]);
  ASSERT_EQ(got->people._length, 1u);
  EXPECT_STREQ(got->people._buffer[0].name, "7");
  EXPECT_DOUBLE_EQ(got->people._buffer[0].position.x, 1.5);
  EXPECT_STREQ(got->header.frame_id, "odom");
  dds_return_loan(rd, s, 1);
}

// The bytes Cyclone writes from the idlc types (what the ros2 sink puts on the wire) are
// those of drivers/ros2msg's codec for the same values, which npm_ros2msg checks against
// @foxglove/rosmsg2-serialization: a writer and a reader in one participant, the
// reader's serialized sample (encapsulation header + CDR) against ros2msg::encode.
// LaserScan, JointState and PointCloud2 (the sink's optional outputs; the cloud with an
// odd-sized tail).
template <class C>
std::vector<std::uint8_t> cyclone_bytes(Participant& p, const std::string& topic, const dds_topic_descriptor_t* d,
                                        const char* ros_type, const C& msg) {
  const dds_entity_t wr = p.writer(topic, d, ros_type, Qos::kDefault);
  const dds_entity_t rd = p.reader(topic, d, ros_type, Qos::kDefault);
  EXPECT_TRUE(wait_for([&] { return matched_readers(wr) == 1; }));
  EXPECT_EQ(dds_write(wr, &msg), DDS_RETCODE_OK);
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(wait_for([&] {
    ddsi_serdata* sd[1];
    dds_sample_info_t si[1];
    if (dds_takecdr(rd, sd, 1, si, DDS_ANY_STATE) != 1) return false;
    out.resize(ddsi_serdata_size(sd[0]));
    ddsi_serdata_to_ser(sd[0], 0, out.size(), out.data());
    ddsi_serdata_unref(sd[0]);
    return true;
  }));
  return out;
}

// Equal but for one thing XTypes 1.3 (7.6.3.1.2) allows and Cyclone does: it pads the
// sample to a multiple of 4 bytes with zeros and puts the count of those bytes in the low
// 2 bits of the encapsulation options (ros2msg, Fast DDS and rosmsg2-serialization leave
// options 0 and do not pad; readers ignore both).
std::vector<std::uint8_t> without_xtypes_padding(std::vector<std::uint8_t> b) {
  if (b.size() < 4) return b;
  const std::size_t pad = b[3] & 0x3;
  EXPECT_EQ(b[2], 0);
  EXPECT_EQ(b.size() % 4, 0u) << "padded to a multiple of 4";
  for (std::size_t i = 0; i < pad && i < b.size(); ++i) EXPECT_EQ(b[b.size() - 1 - i], 0) << "padding is zeros";
  b.resize(b.size() - std::min(pad, b.size() - 4));
  b[3] = 0;
  return b;
}

TEST_F(Dds, CycloneWritesTheBytesOfTheCheckedCodec) {
  Participant a(opts());
  char frame[] = "laser_low";
  {
    float ranges[3] = {1.5f, 2.25f, 30.f};
    sensor_msgs_msg_dds__LaserScan_ c{};
    c.header = {{12, 345}, frame};
    c.angle_min = -2.f, c.angle_max = -1.98f, c.angle_increment = 0.01f, c.range_max = 30.f;
    c.ranges = {3, 3, ranges, false};
    att::ros2msg::LaserScan r;
    r.header = {{12, 345}, "laser_low"};
    r.angle_min = -2.f, r.angle_max = -1.98f, r.angle_increment = 0.01f, r.range_max = 30.f;
    r.ranges = {1.5f, 2.25f, 30.f};
    std::vector<std::uint8_t> want;
    att::ros2msg::encode(r, want);
    EXPECT_EQ(without_xtypes_padding(
                  cyclone_bytes(a, "rt/bytes_scan", &sensor_msgs_msg_dds__LaserScan__desc, "sensor_msgs/msg/LaserScan", c)),
              want);
  }
  {
    char n0[] = "torso_yaw", n1[] = "neck_pan";
    char* names[2] = {n0, n1};
    double pos[2] = {0.1, -0.25}, vel[2] = {0.0, 1.5};
    sensor_msgs_msg_dds__JointState_ c{};
    c.header = {{7, 8}, frame};
    c.name = {2, 2, names, false};
    c.position = {2, 2, pos, false};
    c.velocity = {2, 2, vel, false};
    att::ros2msg::JointState r;
    r.header = {{7, 8}, "laser_low"};
    r.name = {"torso_yaw", "neck_pan"};
    r.position = {0.1, -0.25};
    r.velocity = {0.0, 1.5};
    std::vector<std::uint8_t> want;
    att::ros2msg::encode(r, want);
    EXPECT_EQ(without_xtypes_padding(cyclone_bytes(a, "rt/bytes_joints", &sensor_msgs_msg_dds__JointState__desc,
                                                   "sensor_msgs/msg/JointState", c)),
              want);
  }
  {
    char fx[] = "x", fi[] = "intensity";
    sensor_msgs_msg_dds__PointField_ fields[2] = {{fx, 0, 7, 1}, {fi, 4, 7, 1}};
    std::uint8_t data[5] = {1, 2, 3, 4, 5};  // odd length: trailing padding
    sensor_msgs_msg_dds__PointCloud2_ c{};
    c.header = {{1, 2}, frame};
    c.height = 1, c.width = 1;
    c.fields = {2, 2, fields, false};
    c.point_step = 8, c.row_step = 8;
    c.data = {5, 5, data, false};
    c.is_dense = true;
    att::ros2msg::PointCloud2 r;
    r.header = {{1, 2}, "laser_low"};
    r.height = 1, r.width = 1;
    r.fields = {{"x", 0, 7, 1}, {"intensity", 4, 7, 1}};
    r.point_step = 8, r.row_step = 8;
    r.data = {1, 2, 3, 4, 5};
    r.is_dense = true;
    std::vector<std::uint8_t> want;
    att::ros2msg::encode(r, want);
    const auto got =
        cyclone_bytes(a, "rt/bytes_cloud", &sensor_msgs_msg_dds__PointCloud2__desc, "sensor_msgs/msg/PointCloud2", c);
    EXPECT_EQ(got[3], 2) << "5 data bytes + is_dense end 2 bytes short of a multiple of 4";
    EXPECT_EQ(without_xtypes_padding(got), want);
  }
}

// ROS 2's four profiles, as a second participant sees the writers in DCPSPublication:
// reliability, history depth, durability, and plain CDR (XCDR1) as the only data
// representation.
TEST_F(Dds, EveryQosProfileAsAPeerSeesIt) {
  Participant a(opts());
  Participant b(opts());
  struct Want {
    const char* topic;
    Qos q;
    dds_reliability_kind_t rel;
    int32_t depth;
    dds_durability_kind_t dur;
  };
  const Want want[] = {{"rt/q_sensor", Qos::kSensor, DDS_RELIABILITY_BEST_EFFORT, 5, DDS_DURABILITY_VOLATILE},
                       {"rt/q_default", Qos::kDefault, DDS_RELIABILITY_RELIABLE, 10, DDS_DURABILITY_VOLATILE},
                       {"rt/q_tf", Qos::kTf, DDS_RELIABILITY_RELIABLE, 100, DDS_DURABILITY_VOLATILE},
                       {"rt/q_latched", Qos::kLatched, DDS_RELIABILITY_RELIABLE, 1, DDS_DURABILITY_TRANSIENT_LOCAL}};
  for (const Want& w : want)
    a.writer(w.topic, &tf2_msgs_msg_dds__TFMessage__desc, "tf2_msgs/msg/TFMessage", w.q);
  const dds_entity_t pubr = dds_create_reader(b.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  std::map<std::string, std::string> seen;  // topic -> what b sees, "" until it matches
  ASSERT_TRUE(wait_for([&] {
    void* s[16] = {};
    dds_sample_info_t si[16];
    const int n = dds_read(pubr, s, si, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!si[i].valid_data) continue;
      auto* e = static_cast<dds_builtintopic_endpoint_t*>(s[i]);
      for (const Want& w : want) {
        if (std::string(e->topic_name) != w.topic) continue;
        dds_reliability_kind_t rk;
        dds_duration_t t;
        dds_history_kind_t hk;
        int32_t depth = 0;
        dds_durability_kind_t dk;
        uint32_t nrep = 0;
        dds_data_representation_id_t* reps = nullptr;
        const bool ok = dds_qget_reliability(e->qos, &rk, &t) && dds_qget_history(e->qos, &hk, &depth) &&
                        dds_qget_durability(e->qos, &dk) && dds_qget_data_representation(e->qos, &nrep, &reps);
        std::string got = ok ? "" : "(qos missing)";
        if (ok) {
          if (rk != w.rel) got += " reliability";
          if (hk != DDS_HISTORY_KEEP_LAST || depth != w.depth) got += " history " + std::to_string(depth);
          if (dk != w.dur) got += " durability";
          if (nrep != 1 || reps[0] != DDS_DATA_REPRESENTATION_XCDR1) got += " data representation";
        }
        dds_free(reps);
        seen[w.topic] = got.empty() ? "ok" : got;
      }
    }
    if (n > 0) dds_return_loan(pubr, s, n);
    return seen.size() == 4;
  }));
  for (const Want& w : want) EXPECT_EQ(seen[w.topic], "ok") << w.topic << " (" << to_string(w.q) << ")";
}

TEST_F(Dds, ABestEffortWriterDoesNotMatchAReliableReader) {
  Participant a(opts());
  Participant b(opts());
  const dds_entity_t wr = a.writer("rt/scan", &sensor_msgs_msg_dds__LaserScan__desc, "sensor_msgs/msg/LaserScan", Qos::kSensor);
  b.reader("rt/scan", &sensor_msgs_msg_dds__LaserScan__desc, "sensor_msgs/msg/LaserScan", Qos::kDefault);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(matched_readers(wr), 0);
  b.reader("rt/scan", &sensor_msgs_msg_dds__LaserScan__desc, "sensor_msgs/msg/LaserScan", Qos::kSensor);
  EXPECT_TRUE(wait_for([&] { return matched_readers(wr) == 1; }));
}

TEST_F(Dds, DiscoveryInfoInBothGidLayouts) {
  for (const Distro d : {Distro::kHumble, Distro::kJazzy}) {
    Participant a(opts());
    Participant b(opts());
    a.writer("rt/people", &people_msgs_msg_dds__People__desc, "people_msgs/msg/People", Qos::kDefault);
    Graph g(a, d, "/", "attentiond");
    g.publish();
    const bool humble = d == Distro::kHumble;
    // a late-joining reader gets it (TRANSIENT_LOCAL)
    const dds_entity_t rd = b.reader("ros_discovery_info", discovery_descriptor(d),
                                     "rmw_dds_common/msg/ParticipantEntitiesInfo", Qos::kLatched);
    void* s[4] = {};
    dds_sample_info_t si[4];
    int n = 0;
    // b's own info is not published; what arrives is a's (humble: the type name is the real one)
    ASSERT_TRUE(wait_for([&] { return (n = dds_take(rd, s, si, 4, 4)) > 0; })) << (humble ? "humble" : "jazzy");
    const Gid ga = a.gid();
    if (humble) {
      auto* info = static_cast<rmw_dds_common_humble_msg_dds__ParticipantEntitiesInfo_*>(s[0]);
      EXPECT_EQ(std::memcmp(info->gid.data, ga.data(), 16), 0);
      for (int i = 16; i < 24; ++i) EXPECT_EQ(info->gid.data[i], 0);
      ASSERT_EQ(info->node_entities_info_seq._length, 1u);
      EXPECT_STREQ(info->node_entities_info_seq._buffer[0].node_name, "attentiond");
      EXPECT_STREQ(info->node_entities_info_seq._buffer[0].node_namespace, "/");
      EXPECT_EQ(info->node_entities_info_seq._buffer[0].writer_gid_seq._length, 2u);  // people + the info itself
    } else {
      auto* info = static_cast<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(s[0]);
      EXPECT_EQ(std::memcmp(info->gid.data, ga.data(), 16), 0);
      ASSERT_EQ(info->node_entities_info_seq._length, 1u);
      EXPECT_STREQ(info->node_entities_info_seq._buffer[0].node_name, "attentiond");
      EXPECT_EQ(info->node_entities_info_seq._buffer[0].writer_gid_seq._length, 2u);
    }
    dds_return_loan(rd, s, n);
  }
}

}  // namespace
