// Leg and torso detection on a synthetic 1081-beam scan (Hokuyo UTM-30LX geometry,
// 270 deg) with 10 people in view (two legs each in the low scan, an elliptical torso
// each in the upper scan), in a room with walls, a table and chairs. The leg model is
// the shipped one (config/models/legs.yaml). Budget (issue 4): detection + tracking of
// one pair of scans < 200 us median; detection alone should stay well under 100 us.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/people/leg_detector.hpp"
#include "core/people/synthetic_scan.hpp"
#include "core/people/torso_detector.hpp"

namespace {

using namespace att::core::people;

struct Scene {
  att::hal::LaserScan low, high;
};

Scene make_scene() {
  synth::World low, high;
  for (auto* w : {&low, &high}) {
    w->lines.push_back({{6, -6}, {6, 6}});
    w->lines.push_back({{-3, 5}, {6, 5}});
    w->lines.push_back({{-3, -5}, {6, -5}});
  }
  // Table legs and chair legs (thin) in the low scan, the table top edge in the high one.
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(4.5, 3.0), Eigen::Vector2d(4.5, 4.0), Eigen::Vector2d(5.3, 3.0)})
    low.circles.push_back({c, 0.025});
  high.lines.push_back({{4.4, 2.9}, {4.4, 4.1}});
  for (int i = 0; i < 10; ++i) {
    const double a = -2.0 + 0.42 * i, r = 1.2 + 0.35 * (i % 5);
    const Eigen::Vector2d c(r * std::cos(a), r * std::sin(a));
    const Eigen::Vector2d side(-std::sin(a), std::cos(a));
    low.circles.push_back({c + 0.12 * side, 0.06});
    low.circles.push_back({c - 0.12 * side, 0.06});
    high.ellipses.push_back({c, 0.13, 0.21, a});
  }
  return {synth::render_utm30(low, 0.01, 1), synth::render_utm30(high, 0.01, 2)};
}

const std::string kModel = std::string(ATT_SOURCE_ROOT) + "/config/models/legs.yaml";

void BM_LegDetect(benchmark::State& st) {
  if (!std::filesystem::exists(kModel)) {
    st.SkipWithError("no shipped leg model (run attention-train legs)");
    return;
  }
  const Scene s = make_scene();
  const LegDetector det({}, kModel);
  std::size_t n = 0;
  for (auto _ : st) {
    auto d = det.detect(s.low);
    n = d.size();
    benchmark::DoNotOptimize(d);
  }
  st.counters["legs"] = static_cast<double>(n);
}
BENCHMARK(BM_LegDetect)->Unit(benchmark::kMicrosecond);

void BM_LegCandidates(benchmark::State& st) {  // segmentation + features, no classifier
  const Scene s = make_scene();
  std::vector<LegCandidate> c;
  for (auto _ : st) {
    extract_leg_candidates({}, s.low, c);
    benchmark::DoNotOptimize(c.data());
  }
  st.counters["segments"] = static_cast<double>(c.size());
}
BENCHMARK(BM_LegCandidates)->Unit(benchmark::kMicrosecond);

void BM_TorsoDetect(benchmark::State& st) {
  const Scene s = make_scene();
  const TorsoDetector det;
  std::size_t n = 0;
  for (auto _ : st) {
    auto d = det.detect(s.high);
    n = d.size();
    benchmark::DoNotOptimize(d);
  }
  st.counters["torsos"] = static_cast<double>(n);
}
BENCHMARK(BM_TorsoDetect)->Unit(benchmark::kMicrosecond);

void BM_DetectPair(benchmark::State& st) {  // what the tracker thread runs per scan pair
  if (!std::filesystem::exists(kModel)) {
    st.SkipWithError("no shipped leg model (run attention-train legs)");
    return;
  }
  const Scene s = make_scene();
  const LegDetector legs({}, kModel);
  const TorsoDetector torso;
  for (auto _ : st) {
    auto a = legs.detect(s.low);
    auto b = torso.detect(s.high);
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
  }
}
BENCHMARK(BM_DetectPair)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
