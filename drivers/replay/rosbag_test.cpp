#include "drivers/replay/rosbag.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>

#include "drivers/replay/annotated_scans.hpp"

namespace att::drivers::replay {
namespace {

const std::string kData = std::string(ATT_DATA_DIR) + "/laser/";
constexpr double kPi = 3.14159265358979323846;

std::vector<char> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("att_rosbag_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

void spit(const std::string& p, const std::vector<char>& b, std::size_t n) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(b.data(), static_cast<std::streamsize>(n));
}

// Opens, reads and deserialises everything; returns "" or the error text.
std::string read_all(const std::string& path) {
  try {
    BagReader b(path);
    std::vector<std::uint8_t> buf;
    for (const auto& m : b.messages()) {
      b.read(m, buf);
      const std::string& type = b.connection(m).type;
      if (is_laser_scan_type(type)) {
        RosLaserScan s;
        deserialize(buf.data(), buf.size(), s);
      } else if (is_pose_array_type(type)) {
        RosPoseArray s;
        deserialize(buf.data(), buf.size(), s);
      }
    }
    return {};
  } catch (const BagError& e) {
    return e.what();
  } catch (const MessageError& e) {
    return e.what();
  }
}

TEST(RosBag, ReadsRealAnnotatedBag) {
  BagReader b(kData + "positive_7_extracted.bag");
  const auto topics = b.topics();
  ASSERT_EQ(topics.size(), 3u);
  EXPECT_EQ(topics[0], "/leg_cluster_positions");
  EXPECT_EQ(topics[1], "/training_scan");
  EXPECT_EQ(b.topic_type("/training_scan"), "sensor_msgs/LaserScan");
  EXPECT_EQ(b.topic_type("/leg_cluster_positions"), "geometry_msgs/PoseArray");
  EXPECT_EQ(b.message_count("/training_scan"), 267u);
  EXPECT_EQ(b.message_count("/leg_cluster_positions"), 267u);
  EXPECT_EQ(b.messages().size(), 3u * 267u);
  for (const auto& c : b.connections()) {
    if (c.topic == "/training_scan") {
      EXPECT_EQ(c.md5sum, kLaserScanMd5);
      EXPECT_NE(c.message_definition.find("float32[] ranges"), std::string::npos);
    }
  }

  std::vector<std::uint8_t> buf;
  const auto scans = b.messages({"/training_scan"});
  ASSERT_EQ(scans.size(), 267u);
  b.read(scans.front(), buf);
  RosLaserScan s;
  deserialize(buf.data(), buf.size(), s);
  EXPECT_EQ(s.ranges.size(), 768u);
  EXPECT_NEAR(s.angle_min, -135.0 * kPi / 180.0, 1e-4);
  EXPECT_NEAR(s.angle_increment, 270.0 / 768.0 * kPi / 180.0, 1e-5);
  EXPECT_NEAR(s.angle_max, s.angle_min + 767 * s.angle_increment, 1e-4);
  EXPECT_FLOAT_EQ(s.range_max, 11.f);
  EXPECT_EQ(s.header.frame_id, "rear_laser");
  EXPECT_GT(s.header.stamp.sec, 1390000000u);

  hal::LaserScan h;
  to_hal(s, h);
  EXPECT_EQ(h.ranges_m.size(), 768u);
  EXPECT_EQ(h.header.frame_id.view(), "rear_laser");
}

TEST(RosBag, ReadsNegativeBagWithThreeScanners) {
  BagReader b(kData + "negative_2.bag");
  EXPECT_EQ(b.topics(), (std::vector<std::string>{"/left_scan", "/rear_scan", "/right_scan"}));
  EXPECT_EQ(b.message_count("/left_scan"), 435u);
  EXPECT_EQ(b.message_count("/rear_scan"), 435u);
  EXPECT_EQ(b.message_count("/right_scan"), 434u);
  const auto all = b.messages(std::vector<std::string>{});
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_LE(all[i - 1].time.ns(), all[i].time.ns());
  EXPECT_NEAR(b.end_time().seconds() - b.start_time().seconds(), 57.8, 0.5);
}

TEST(RosBag, AnnotatedScansPairUp) {
  std::size_t scans = 0, legs = 0;
  for (int k : {1, 2, 3, 4, 6, 7}) {
    const auto a = load_annotated_scans(kData + "positive_" + std::to_string(k) + "_extracted.bag");
    scans += a.size();
    for (const auto& s : a) {
      legs += s.annotations_m.size();
      for (const auto& p : s.annotations_m) EXPECT_LT(p.norm(), 11.0);
    }
  }
  EXPECT_EQ(scans, 1204u);  // as documented in ../shared/data/README.md
  EXPECT_EQ(legs, 1852u);
}

// load_annotations reads the same annotation messages alone (track-bag's --gt-legs-topic).
TEST(RosBag, AnnotationsAloneMatchThePairedScans) {
  const std::string bag = kData + "positive_7_extracted.bag";
  const auto paired = load_annotated_scans(bag);
  const auto alone = load_annotations(bag, "/leg_cluster_positions");
  ASSERT_EQ(alone.size(), paired.size());
  for (std::size_t i = 0; i < alone.size(); ++i) {
    ASSERT_EQ(alone[i].size(), paired[i].annotations_m.size()) << "message " << i;
    for (std::size_t j = 0; j < alone[i].size(); ++j) EXPECT_EQ(alone[i][j], paired[i].annotations_m[j]);
  }
  EXPECT_THROW(load_annotations(bag, "/training_scan"), std::runtime_error);  // not a PoseArray topic
}

TEST(RosBag, LoadScansOfAllTopics) {
  const auto s = load_scans(kData + "negative_2.bag");
  EXPECT_EQ(s.size(), 1304u);
  EXPECT_THROW(load_scans(kData + "negative_2.bag", {"/nope"}), std::runtime_error);
}

TEST(RosBag, MissingFileAndGarbage) {
  try {
    BagReader b("/nonexistent.bag");
    FAIL();
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent.bag"), std::string::npos);
  }
  const std::string p = temp_path("garbage.bag");
  std::vector<char> junk(1000);
  std::mt19937 rng(1);
  for (auto& c : junk) c = static_cast<char>(rng());
  spit(p, junk, junk.size());
  const std::string err = read_all(p);
  EXPECT_NE(err.find("not a ROS bag"), std::string::npos) << err;
  std::filesystem::remove(p);
}

TEST(RosBag, TruncatedCopiesGiveClearErrors) {
  const std::string src = kData + "positive_2_extracted.bag";
  const auto bytes = slurp(src);
  ASSERT_GT(bytes.size(), 100000u);
  const std::string p = temp_path("trunc.bag");
  std::vector<std::size_t> cuts = {0, 5, 13, 15, 30, 4000, 4200, bytes.size() / 3, bytes.size() / 2,
                                   bytes.size() - 1};
  std::mt19937 rng(7);
  for (int i = 0; i < 20; ++i) cuts.push_back(rng() % bytes.size());
  for (std::size_t n : cuts) {
    spit(p, bytes, n);
    const std::string err = read_all(p);
    ASSERT_FALSE(err.empty()) << "a bag cut at " << n << " bytes opened without error";
    EXPECT_NE(err.find(p), std::string::npos) << err;
    if (n >= 13) {
      EXPECT_NE(err.find("offset"), std::string::npos) << err;
    }
  }
  // Mid-chunk cut: the message says truncated.
  spit(p, bytes, bytes.size() / 2);
  EXPECT_NE(read_all(p).find("truncated"), std::string::npos) << read_all(p);
  std::filesystem::remove(p);
}

TEST(RosBag, CorruptedBytesNeverCrash) {
  const auto bytes = slurp(kData + "positive_2_extracted.bag");
  const std::string p = temp_path("corrupt.bag");
  std::mt19937 rng(3);
  int errors = 0;
  for (int round = 0; round < 40; ++round) {
    auto b = bytes;
    for (int k = 0; k < 4; ++k) {
      // Corrupt bytes near record structure more often than payload: the first 64 KiB.
      const std::size_t at = (round % 2 ? rng() % 65536 : rng() % b.size());
      b[at] = static_cast<char>(rng());
    }
    spit(p, b, b.size());
    errors += read_all(p).empty() ? 0 : 1;  // either fine or a clean error
  }
  EXPECT_GT(errors, 0);
  std::filesystem::remove(p);
}

TEST(RosBag, DeserialisersRejectShortMessages) {
  RosLaserScan s;
  s.header.frame_id = "laser";
  s.header.stamp = {12, 34};
  s.ranges = {1.f, 2.f, 3.f};
  std::vector<std::uint8_t> buf;
  serialize(s, buf);
  RosLaserScan r;
  deserialize(buf.data(), buf.size(), r);
  EXPECT_EQ(r.ranges, s.ranges);
  EXPECT_EQ(r.header.stamp, s.header.stamp);
  for (std::size_t n = 0; n < buf.size(); ++n) EXPECT_THROW(deserialize(buf.data(), n, r), MessageError) << n;
  // An absurd array length is rejected before allocating.
  buf[buf.size() - 4] = 0xff;
  buf[buf.size() - 1] = 0x7f;
  EXPECT_THROW(deserialize(buf.data(), buf.size(), r), MessageError);
}

TEST(RosBag, OdometryPoseArrayTfRoundTrip) {
  RosOdometry o;
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  o.pose.position = {1, 2, 0};
  o.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  o.linear = {0.3, 0.1, 0};
  o.angular = {0, 0, -0.2};
  std::vector<std::uint8_t> buf;
  serialize(o, buf);
  EXPECT_EQ(buf.size(), 4u + 8 + 4 + 4 + 4 + 9 + 56 + 288 + 48 + 288);
  RosOdometry r;
  deserialize(buf.data(), buf.size(), r);
  hal::Odometry h;
  to_hal(r, h);
  EXPECT_DOUBLE_EQ(h.x_m, 1);
  EXPECT_DOUBLE_EQ(h.y_m, 2);
  EXPECT_NEAR(h.yaw_rad, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(h.vx_m_s, 0.3);
  EXPECT_DOUBLE_EQ(h.wz_rad_s, -0.2);
  EXPECT_THROW(deserialize(buf.data(), buf.size() - 1, r), MessageError);

  RosTfMessage tf;
  tf.transforms.resize(2);
  tf.transforms[1].child_frame_id = "laser";
  tf.transforms[1].translation = {0.2, 0, 0.24};
  serialize(tf, buf);
  RosTfMessage tr;
  deserialize(buf.data(), buf.size(), tr);
  ASSERT_EQ(tr.transforms.size(), 2u);
  EXPECT_EQ(tr.transforms[1].child_frame_id, "laser");
  EXPECT_DOUBLE_EQ(tr.transforms[1].translation.z(), 0.24);
  EXPECT_THROW(deserialize(buf.data(), buf.size() - 3, tr), MessageError);
}

class WriterRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(WriterRoundTrip, WrittenBagReadsBack) {
  const std::string comp = GetParam();
  if ((comp == "bz2" && !kBagSupportsBz2) || (comp == "lz4" && !kBagSupportsLz4)) GTEST_SKIP() << comp;
  const std::string p = temp_path("written_" + comp + ".bag");
  {
    BagWriter w(p, comp, 4000);  // small chunks: several of them
    const auto scan = w.add_connection("/scan", "sensor_msgs/LaserScan", kLaserScanMd5);
    const auto tf = w.add_connection("/tf", "tf2_msgs/TFMessage", kTfMessageMd5);
    std::vector<std::uint8_t> buf;
    for (std::uint32_t i = 0; i < 50; ++i) {
      RosLaserScan s;
      s.header.seq = i;
      s.header.stamp = {100 + i / 10, (i % 10) * 100000000u};
      s.ranges.assign(100, static_cast<float>(i));
      serialize(s, buf);
      w.write(scan, s.header.stamp, buf);
      RosTfMessage t;
      t.transforms.resize(1);
      serialize(t, buf);
      w.write(tf, s.header.stamp, buf);
    }
    w.close();
  }
  BagReader b(p);
  EXPECT_EQ(b.message_count("/scan"), 50u);
  EXPECT_EQ(b.message_count("/tf"), 50u);
  std::vector<std::uint8_t> buf;
  const auto m = b.messages({"/scan"});
  b.read(m[42], buf);
  RosLaserScan s;
  deserialize(buf.data(), buf.size(), s);
  EXPECT_EQ(s.header.seq, 42u);
  EXPECT_FLOAT_EQ(s.ranges[7], 42.f);
  std::filesystem::remove(p);
}

INSTANTIATE_TEST_SUITE_P(Compression, WriterRoundTrip, ::testing::Values("none", "bz2", "lz4"));

// A compressed chunk whose header claims (almost) the largest plausible size, 1 GiB,
// for a few kB of data: a clear error, and the reader allocates what the data
// decompresses to, not the claim (found by fuzz_rosbag: each such input took 1 GiB).
class ClaimedChunkSize : public ::testing::TestWithParam<std::string> {};

TEST_P(ClaimedChunkSize, AHugeClaimIsAnErrorWithoutAllocatingIt) {
  const std::string comp = GetParam();
  if ((comp == "bz2" && !kBagSupportsBz2) || (comp == "lz4" && !kBagSupportsLz4)) GTEST_SKIP() << comp;
  const std::string p = temp_path("claim_" + comp + ".bag");
  {
    BagWriter w(p, comp);
    const auto scan = w.add_connection("/scan", "sensor_msgs/LaserScan", kLaserScanMd5);
    std::vector<std::uint8_t> buf;
    RosLaserScan s;
    s.ranges.assign(100, 1.f);
    serialize(s, buf);
    w.write(scan, {100, 0}, buf);
    w.close();
  }
  std::vector<char> b = slurp(p);
  const std::string key = "size=";
  const auto at = std::search(b.begin(), b.end(), key.begin(), key.end());
  ASSERT_NE(at, b.end());
  const std::uint32_t claim = (1u << 30) - 1;
  for (int i = 0; i < 4; ++i) *(at + static_cast<long>(key.size()) + i) = static_cast<char>((claim >> (8 * i)) & 0xff);
  spit(p, b, b.size());
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  const std::string err = read_all(p);
  getrusage(RUSAGE_SELF, &after);
  EXPECT_NE(err.find("claimed 1073741823 bytes"), std::string::npos) << err;
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 64 * 1024) << "peak resident memory grew by " << after.ru_maxrss - before.ru_maxrss << " kB";
  std::filesystem::remove(p);
}

INSTANTIATE_TEST_SUITE_P(Compression, ClaimedChunkSize, ::testing::Values("bz2", "lz4"));

}  // namespace
}  // namespace att::drivers::replay
