#include "drivers/mcap/mcap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "drivers/ros2msg/messages.hpp"

using namespace att;
namespace fs = std::filesystem;

namespace {
std::string temp_path(const std::string& name) {
  return (fs::path(::testing::TempDir()) / ("mcap_test_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::vector<uint8_t> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void spit(const std::string& p, const std::vector<uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Writes n scans on /scan and n/2 odometry messages, returns the file size.
void write_sample(const std::string& path, const std::string& compression, int n, uint64_t chunk_size = 4096,
                  bool chunk_crc = true) {
  mcap::WriterOptions o;
  o.compression = compression;
  o.chunk_size = chunk_size;
  o.chunk_crc = chunk_crc;
  mcap::Writer w(path, o);
  uint16_t ss = w.add_schema("sensor_msgs/msg/LaserScan", "ros2msg", ros2msg::schema_text<ros2msg::LaserScan>());
  uint16_t so = w.add_schema("nav_msgs/msg/Odometry", "ros2msg", ros2msg::schema_text<ros2msg::Odometry>());
  uint16_t cs = w.add_channel(ss, "/scan", "cdr", {{"offered_qos_profiles", ""}});
  uint16_t co = w.add_channel(so, "/odom", "cdr");
  w.write_metadata({"rosbag2", {{"serialized_bag_info", "rosbag2_bagfile_information: {version: 8}"}}});
  std::vector<uint8_t> buf;
  for (int i = 0; i < n; ++i) {
    ros2msg::LaserScan s;
    s.header.stamp.sec = i;
    s.ranges.assign(100, 1.0f + static_cast<float>(i));
    ros2msg::encode(s, buf);
    w.write(cs, 1000u * static_cast<uint64_t>(i), 1000u * static_cast<uint64_t>(i), buf, static_cast<uint32_t>(i));
    if (i % 2 == 0) {
      ros2msg::Odometry od;
      od.pose.pose.position.x = i;
      ros2msg::encode(od, buf);
      w.write(co, 1000u * static_cast<uint64_t>(i) + 1, 1000u * static_cast<uint64_t>(i), buf);
    }
  }
  w.close();
  EXPECT_EQ(w.messages_written(), static_cast<uint64_t>(n + (n + 1) / 2));
}
}  // namespace

class McapCompression : public ::testing::TestWithParam<std::string> {};

TEST_P(McapCompression, RoundTripsWithSummaryAndCrcs) {
  std::string p = temp_path("rt_" + GetParam() + ".mcap");
  write_sample(p, GetParam(), 60);
  mcap::Reader r(p);
  EXPECT_EQ(r.profile(), "ros2");
  EXPECT_EQ(r.library(), "attentiond");
  ASSERT_TRUE(r.has_summary());
  ASSERT_TRUE(r.statistics());
  EXPECT_EQ(r.statistics()->message_count, 90u);
  EXPECT_EQ(r.statistics()->channel_message_counts.at(0), 60u);
  EXPECT_EQ(r.statistics()->channel_message_counts.at(1), 30u);
  EXPECT_EQ(r.statistics()->metadata_count, 1u);
  EXPECT_GT(r.chunk_indexes().size(), 3u);  // ~500 bytes a scan, 4 KiB chunks
  EXPECT_EQ(r.chunk_indexes().front().compression, GetParam());
  EXPECT_EQ(r.schemas().at(1).name, "sensor_msgs/msg/LaserScan");
  EXPECT_EQ(r.channels().at(1).topic, "/odom");
  int scans = 0;
  mcap::ScanResult res = r.read_messages([&](const mcap::Message& m) {
    if (m.channel->topic == "/scan") {
      ros2msg::LaserScan s;
      ros2msg::decode(m.data.data(), m.data.size(), s);
      EXPECT_EQ(s.header.stamp.sec, scans);
      EXPECT_EQ(m.sequence, static_cast<uint32_t>(scans));
      EXPECT_EQ(s.ranges.at(99), 1.0f + static_cast<float>(scans));
      ++scans;
    }
  });
  EXPECT_TRUE(res.complete) << res.reason;
  EXPECT_TRUE(res.data_crc_checked);
  EXPECT_EQ(res.messages, 90u);
  EXPECT_EQ(scans, 60);
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].name, "rosbag2");
  fs::remove(p);
}

// Chunks of 1 MiB compressed streaming in 256 KiB pieces (the writer's stage): messages
// of 1 byte to 300 kB land on every side of a piece boundary; every byte comes back in
// order and the chunk and data CRCs check.
TEST_P(McapCompression, StreamedChunksAcrossStageBoundariesReadBackExactly) {
  const std::string path = temp_path("stream_" + GetParam() + ".mcap");
  mcap::WriterOptions o;
  o.compression = GetParam();
  o.chunk_size = 1 << 20;
  std::vector<std::vector<uint8_t>> sent;
  {
    mcap::Writer w(path, o);
    const uint16_t s = w.add_schema("raw", "", std::string_view("x"));
    const uint16_t c = w.add_channel(s, "/blob", "");
    uint32_t seed = 7;
    for (int i = 0; i < 60; ++i) {
      seed = seed * 1664525u + 1013904223u;
      const size_t n = i % 7 == 0 ? 300000 : 1 + seed % 70000;
      std::vector<uint8_t> m(n);
      for (size_t k = 0; k < n; ++k) m[k] = static_cast<uint8_t>((k * 31 + static_cast<size_t>(i)) % 251);
      w.write(c, static_cast<uint64_t>(i), static_cast<uint64_t>(i), m, static_cast<uint32_t>(i));
      sent.push_back(std::move(m));
    }
    w.close();
  }
  mcap::Reader r(path);
  ASSERT_TRUE(r.has_summary());
  EXPECT_GT(r.chunk_indexes().size(), 3u);
  std::size_t k = 0;
  const auto res = r.read_messages([&](const mcap::Message& m) {
    ASSERT_LT(k, sent.size());
    EXPECT_EQ(m.sequence, k);
    EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), sent[k].begin(), sent[k].end())) << "message " << k;
    ++k;
  });
  EXPECT_TRUE(res.complete) << res.reason;
  EXPECT_TRUE(res.data_crc_checked);
  EXPECT_EQ(k, sent.size());
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(All, McapCompression, ::testing::Values("", "lz4", "zstd"),
                         [](const auto& info) { return info.param.empty() ? std::string("none") : info.param; });

TEST(Mcap, EveryCutReadsUpToTheLastCompleteChunk) {
  std::string p = temp_path("cut.mcap"), q = temp_path("cut_part.mcap");
  write_sample(p, "zstd", 40, 2048);
  std::vector<uint8_t> whole = slurp(p);
  uint64_t last = 0;
  int cuts = 0;
  for (size_t n = 8 + 9 + 22; n < whole.size(); n += 97, ++cuts) {  // from the end of the Header
    spit(q, std::vector<uint8_t>(whole.begin(), whole.begin() + static_cast<long>(n)));
    mcap::Reader r(q);
    EXPECT_FALSE(r.has_summary());
    uint64_t seen = 0;
    mcap::ScanResult res = r.read_messages([&](const mcap::Message&) { ++seen; });
    EXPECT_EQ(res.messages, seen);
    EXPECT_GE(seen, last) << "cut at " << n;  // a longer prefix never gives fewer messages
    last = seen;
    if (!res.complete) {
      EXPECT_FALSE(res.reason.empty());
      EXPECT_LE(res.stopped_at, n);
    }
  }
  EXPECT_GT(cuts, 20);
  EXPECT_GT(last, 40u);  // the cut just before the end still has most of the messages
  fs::remove(p);
  fs::remove(q);
}

TEST(Mcap, CorruptChunkIsAClearError) {
  std::string p = temp_path("corrupt.mcap");
  write_sample(p, "", 20);
  std::vector<uint8_t> b = slurp(p);
  // flip a byte in the middle of the first chunk's (uncompressed) records
  mcap::ChunkIndex first;
  {
    mcap::Reader r(p);
    first = r.chunk_indexes().at(0);
  }
  b[first.chunk_start_offset + first.chunk_length - 10] ^= 0x55;
  spit(p, b);
  mcap::Reader r(p);
  try {
    r.read_messages([](const mcap::Message&) {});
    FAIL() << "no error";
  } catch (const mcap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

// Without the chunk CRC (rosbag2's default) a compressed chunk carries its codec's own
// checksum: a corrupt chunk still fails when it is read, before any of its messages.
TEST(Mcap, WithoutChunkCrcTheCodecChecksumCatchesACorruptChunk) {
  for (const std::string c : {"zstd", "lz4"}) {
    std::string p = temp_path("nocrc_" + c + ".mcap");
    write_sample(p, c, 60, 4096, false);
    std::vector<uint8_t> b = slurp(p);
    mcap::ChunkIndex first;
    {
      mcap::Reader r(p);
      first = r.chunk_indexes().at(0);
      uint64_t n = 0;
      EXPECT_TRUE(r.read_messages([&](const mcap::Message&) { ++n; }).complete) << c;  // intact, it reads
      EXPECT_EQ(n, 90u) << c;
    }
    uint32_t ucrc = 1;  // the Chunk record: opcode, length, start, end, uncompressed size, CRC
    std::memcpy(&ucrc, b.data() + first.chunk_start_offset + 1 + 8 + 24, 4);
    EXPECT_EQ(ucrc, 0u) << c << ": no chunk CRC written";
    b[first.chunk_start_offset + first.chunk_length - 40] ^= 0x55;  // inside the packed records
    spit(p, b);
    mcap::Reader r(p);
    uint64_t n = 0;
    try {
      r.read_messages([&](const mcap::Message&) { ++n; });
      ADD_FAILURE() << c << ": no error";
    } catch (const mcap::Error& e) {
      EXPECT_NE(std::string(e.what()).find("Chunk record"), std::string::npos) << e.what();
    }
    EXPECT_EQ(n, 0u) << c << ": messages of the corrupt chunk were delivered";
    fs::remove(p);
  }
}

TEST(Mcap, CorruptSummaryIsAClearError) {
  std::string p = temp_path("summary.mcap");
  write_sample(p, "lz4", 10);
  std::vector<uint8_t> b = slurp(p);
  b[b.size() - 8 - 29 - 5] ^= 1;  // inside the summary offsets
  spit(p, b);
  try {
    mcap::Reader r(p);
    FAIL() << "no error";
  } catch (const mcap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("summary CRC"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

TEST(Mcap, NotMcapAndHugeLengthsAreRejected) {
  std::string p = temp_path("bad.mcap");
  spit(p, std::vector<uint8_t>(64, 'x'));
  EXPECT_THROW(mcap::Reader{p}, mcap::Error);
  // a Header claiming 2^63 bytes
  std::vector<uint8_t> b = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n', 0x01, 0, 0, 0, 0, 0, 0, 0, 0x80, 0, 0};
  spit(p, b);
  EXPECT_THROW(mcap::Reader{p}, mcap::Error);
  // a chunk whose uncompressed size exceeds the reader's limit is refused before inflating
  write_sample(p, "zstd", 5);
  mcap::ReaderOptions o;
  o.max_uncompressed_bytes = 100;
  mcap::Reader r(p, o);
  EXPECT_THROW(r.read_messages([](const mcap::Message&) {}), mcap::Error);
  fs::remove(p);
}

// Each rejected file used to leave its FILE and descriptor open (the constructor threw
// after fopen, so no destructor closed it; found by fuzz_mcap): a replay tool or a
// daemon opening bad files ran out of descriptors.
TEST(Mcap, ARejectedFileLeavesNoDescriptorOpen) {
  auto open_fds = [] {
    std::size_t n = 0;
    for (auto it = fs::directory_iterator("/proc/self/fd"); it != fs::directory_iterator(); ++it) ++n;
    return n;
  };
  std::string p = temp_path("rejected.mcap");
  std::string s = temp_path("summary_rejected.mcap");
  spit(p, std::vector<uint8_t>(64, 'x'));
  write_sample(s, "lz4", 10);
  std::vector<uint8_t> b = slurp(s);
  b[b.size() - 8 - 29 - 5] ^= 1;  // a corrupt summary: thrown late in the constructor
  spit(s, b);
  const std::size_t before = open_fds();
  for (int i = 0; i < 20; ++i) {
    EXPECT_THROW(mcap::Reader{p}, mcap::Error);
    EXPECT_THROW(mcap::Reader{s}, mcap::Error);
  }
  EXPECT_EQ(open_fds(), before);
  fs::remove(p);
  fs::remove(s);
}

TEST(Mcap, WriterRefusesBadUse) {
  std::string p = temp_path("use.mcap");
  mcap::WriterOptions o;
  o.compression = "bz2";
  EXPECT_THROW(mcap::Writer(p, o), mcap::Error);
  mcap::Writer w(p);
  std::vector<uint8_t> d{1};
  EXPECT_THROW(w.write(3, 0, 0, d), mcap::Error);
  EXPECT_THROW(w.add_channel(9, "/x", "cdr"), mcap::Error);
  EXPECT_THROW(mcap::Writer("/nonexistent-dir/x.mcap"), mcap::Error);
  w.close();
  fs::remove(p);
}

TEST(Mcap, Crc32MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(mcap::crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xcbf43926u);
  // continuing a CRC over two pieces equals one pass
  EXPECT_EQ(mcap::crc32(reinterpret_cast<const uint8_t*>(s) + 4, 5, mcap::crc32(reinterpret_cast<const uint8_t*>(s), 4)),
            0xcbf43926u);
}
