// SCIP 2.0 decoding of a 1081-beam ME scan (ranges + intensities): budget < 20 us.
#include <benchmark/benchmark.h>

#include "drivers/hokuyo/scip.hpp"
#include "drivers/hokuyo/scip_emulator.hpp"

using namespace att::drivers::hokuyo;

static std::string one_scan_bytes() {
  ScipEmulator emu(emulator_model("utm30lx"), [](std::uint64_t, double, auto& r, auto& in) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      r[i] = 500 + static_cast<std::uint32_t>((i * 37) % 20000);
      in[i] = 1000 + static_cast<std::uint32_t>(i % 700);
    }
  });
  emu.on_bytes("ME0000108001000\n", 0.0);
  return emu.tick(1.0);
}

static void BM_DecodeMeScan1081(benchmark::State& st) {
  const std::string bytes = one_scan_bytes();
  ScipReplyParser parser(512, 256);
  std::vector<ScipReply> replies;
  replies.reserve(4);
  ScipScan scan;
  for (auto _ : st) {
    parser.recycle(replies);  // as the driver does: line buffers reused
    parser.feed(bytes, replies);
    if (replies.size() != 1 || decode_scan(replies[0], scan) != ScipError::kNone) st.SkipWithError("decode failed");
    benchmark::DoNotOptimize(scan.ranges_mm.data());
  }
  st.SetBytesProcessed(static_cast<int64_t>(st.iterations() * bytes.size()));
}
BENCHMARK(BM_DecodeMeScan1081);

static void BM_DecodeOnly(benchmark::State& st) {
  const std::string bytes = one_scan_bytes();
  ScipReplyParser parser(512, 256);
  std::vector<ScipReply> replies;
  parser.feed(bytes, replies);
  ScipScan scan;
  for (auto _ : st) {
    decode_scan(replies[0], scan);
    benchmark::DoNotOptimize(scan.ranges_mm.data());
  }
}
BENCHMARK(BM_DecodeOnly);

BENCHMARK_MAIN();
