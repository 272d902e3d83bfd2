// CDR encode/decode of the big messages the recorder and the live view carry, and MCAP
// writing/reading of a scan stream per chunk compression (issue 19's recording budget).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "drivers/mcap/mcap.hpp"
#include "drivers/ros2msg/messages.hpp"

using namespace att;

namespace {
ros2msg::LaserScan scan_1081(int i) {
  ros2msg::LaserScan s;
  s.header.frame_id = "laser_low";
  s.header.stamp.sec = i;
  s.angle_min = -2.35f;
  s.angle_max = 2.35f;
  s.angle_increment = 0.00436f;
  s.ranges.resize(1081);
  s.intensities.resize(1081);
  // a room (smooth walls) with the range noise of a real scanner (uniform +-15 mm) and
  // noisy intensities, so that the compression ratios are not flattered
  uint32_t lcg = 12345u + static_cast<uint32_t>(i) * 7919u;
  auto noise = [&] {
    lcg = lcg * 1664525u + 1013904223u;
    return static_cast<float>(lcg >> 8) / static_cast<float>(1u << 24) - 0.5f;
  };
  for (size_t k = 0; k < 1081; ++k) {
    s.ranges[k] = 3.0f + 1.5f * std::sin(static_cast<float>(k) / 120.0f) + 0.03f * noise();
    s.intensities[k] = 2000.0f + 400.0f * noise();
  }
  return s;
}

ros2msg::PointCloud2 tof_cloud() {  // 224 x 172 ToF, x y z intensity float32
  ros2msg::PointCloud2 c;
  c.header.frame_id = "tof";
  c.height = 172;
  c.width = 224;
  for (const char* n : {"x", "y", "z", "intensity"})
    c.fields.push_back({n, static_cast<uint32_t>(4 * c.fields.size()), ros2msg::PointField::FLOAT32, 1});
  c.point_step = 16;
  c.row_step = 16 * 224;
  c.data.resize(static_cast<size_t>(c.row_step) * c.height);
  for (size_t k = 0; k < c.data.size(); ++k) c.data[k] = static_cast<uint8_t>(k * 7);
  return c;
}

void BM_EncodeLaserScan1081(benchmark::State& st) {
  auto s = scan_1081(0);
  std::vector<uint8_t> b;
  for (auto _ : st) {
    ros2msg::encode(s, b);
    benchmark::DoNotOptimize(b.data());
  }
  st.SetBytesProcessed(static_cast<int64_t>(st.iterations() * b.size()));
}
BENCHMARK(BM_EncodeLaserScan1081);

void BM_DecodeLaserScan1081(benchmark::State& st) {
  std::vector<uint8_t> b;
  ros2msg::encode(scan_1081(0), b);
  ros2msg::LaserScan s;
  for (auto _ : st) {
    ros2msg::decode(b.data(), b.size(), s);
    benchmark::DoNotOptimize(s.ranges.data());
  }
  st.SetBytesProcessed(static_cast<int64_t>(st.iterations() * b.size()));
}
BENCHMARK(BM_DecodeLaserScan1081);

void BM_EncodePointCloud2Tof(benchmark::State& st) {
  auto c = tof_cloud();
  std::vector<uint8_t> b;
  for (auto _ : st) {
    ros2msg::encode(c, b);
    benchmark::DoNotOptimize(b.data());
  }
  st.SetBytesProcessed(static_cast<int64_t>(st.iterations() * b.size()));
}
BENCHMARK(BM_EncodePointCloud2Tof);

// 400 scans (10 s of one scanner at 40 Hz) into a file, per compression; reports the
// file size per scan. Arg: 0 none, 1 lz4, 2 zstd.
const char* kCompression[] = {"", "lz4", "zstd"};
void BM_WriteScans(benchmark::State& st) {
  std::string path = (std::filesystem::temp_directory_path() / ("bench_mcap_" + std::to_string(::getpid()) + ".mcap")).string();
  std::vector<std::vector<uint8_t>> msgs(400);
  for (int i = 0; i < 400; ++i) ros2msg::encode(scan_1081(i), msgs[static_cast<size_t>(i)]);
  uint64_t bytes_in = 0, file = 0;
  for (auto _ : st) {
    mcap::WriterOptions o;
    o.compression = kCompression[st.range(0)];
    mcap::Writer w(path, o);
    uint16_t c = w.add_channel(w.add_schema("sensor_msgs/msg/LaserScan", "ros2msg", ros2msg::schema_text<ros2msg::LaserScan>()),
                               "/scan", "cdr");
    for (size_t i = 0; i < msgs.size(); ++i) w.write(c, i * 25'000'000ull, i * 25'000'000ull, msgs[i]);
    w.close();
    file = w.bytes_written();
    for (const auto& m : msgs) bytes_in += m.size();
  }
  st.SetBytesProcessed(static_cast<int64_t>(bytes_in));
  st.counters["file_bytes_per_scan"] = static_cast<double>(file) / 400.0;
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteScans)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_ReadScans(benchmark::State& st) {
  std::string path = (std::filesystem::temp_directory_path() / ("bench_mcap_r_" + std::to_string(::getpid()) + ".mcap")).string();
  {
    mcap::WriterOptions o;
    o.compression = kCompression[st.range(0)];
    mcap::Writer w(path, o);
    uint16_t c = w.add_channel(w.add_schema("sensor_msgs/msg/LaserScan", "ros2msg", ros2msg::schema_text<ros2msg::LaserScan>()),
                               "/scan", "cdr");
    std::vector<uint8_t> b;
    for (int i = 0; i < 400; ++i) {
      ros2msg::encode(scan_1081(i), b);
      w.write(c, static_cast<uint64_t>(i) * 25'000'000ull, 0, b);
    }
  }
  ros2msg::LaserScan s;
  for (auto _ : st) {
    mcap::Reader r(path);
    auto res = r.read_messages([&](const mcap::Message& m) { ros2msg::decode(m.data.data(), m.data.size(), s); });
    if (res.messages != 400) st.SkipWithError("not 400 messages");
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * 400));
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadScans)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
}  // namespace
BENCHMARK_MAIN();
