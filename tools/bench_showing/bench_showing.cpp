// Benchmarks of the showing-gesture pipeline (issue 6): candidate detection per
// 176 x 144 ToF frame (target: median < 1 ms on one core) and recognition of a shown
// object (target: < 20 ms). Run with --benchmark_repetitions=10 for medians.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

#include "core/showing/recogniser.hpp"
#include "core/showing/segmentation.hpp"
#include "core/showing/synthetic.hpp"
#include "core/showing/synthetic_colour.hpp"
#include "hal/malloc_tuning.hpp"

namespace cs = att::core::showing;

namespace {

const std::string kObjects = std::string(ATT_SOURCE_ROOT) + "/config/objects";

void BM_CandidateDetection(benchmark::State& st) {
  att::hal::TofFrame f;
  cs::synthetic::render(cs::synthetic::person_with_object(1.4, 2.6, {0.02, 0.13, 1.0}, {0.19, 0.28, 0.07}), 1.4,
                        0.004, 7, f);
  cs::Segmenter seg;
  const auto T = cs::synthetic::camera_pose(1.4);
  const Eigen::Vector3d head(1.5, 0, 1.63);
  for (auto _ : st) {
    const cs::Cluster* c = seg.candidate(f, T, head);
    benchmark::DoNotOptimize(c);
  }
  st.counters["clusters"] = static_cast<double>(seg.clusters().size());
}
BENCHMARK(BM_CandidateDetection)->Unit(benchmark::kMicrosecond);

const cs::ObjectDatabase& database() {
  static const cs::ObjectDatabase db =
      cs::ObjectDatabase::from_folder(kObjects, cs::RecogniseParams{}, {"detergent", "ketchup", "sponge"},
                                      {"cola", "lemonade", "chips"});
  return db;
}

// Recognition of one view (range(0) = object width in pixels: 60 ~ a 0.1 m box at 1 m).
void BM_Recognition(benchmark::State& st) {
  cs::Recogniser rec(database(), cs::RecogniseParams{});
  const cv::Mat tex = cv::imread(kObjects + "/cornflakes.png");
  cs::synthetic::ViewParams v;
  v.width_px = static_cast<int>(st.range(0));
  v.angle_deg = 8;
  cv::Mat mask;
  const cv::Mat view = cs::synthetic::make_view(tex, v, &mask);
  int known = 0;
  for (auto _ : st) {
    // The pipeline always gives the camera's elevation (here 20 deg): cylinder candidates
    // are matched against their views from about that elevation only.
    const cs::Recognition r = rec.recognise(view, mask, 20.0 * M_PI / 180.0);
    known += r.known;
    benchmark::DoNotOptimize(r);
  }
  st.counters["database_objects"] = static_cast<double>(database().objects().size());
  st.counters["recognised_fraction"] = static_cast<double>(known) / static_cast<double>(st.iterations());
}
// 40 px: a 0.1 m box at 1.4 m; 100: a cereal box at 1 m; 160-240: a cereal box held at 0.6-0.8 m.
BENCHMARK(BM_Recognition)->Arg(40)->Arg(60)->Arg(100)->Arg(160)->Arg(240)->Unit(benchmark::kMillisecond);

// A can (cylinder label, the object with the most views: 8 azimuths x 4 elevations) seen
// from 20 deg above, range(0) px wide, recognised with the elevation hint the pipeline gives.
void BM_RecognitionCylinder(benchmark::State& st) {
  cs::Recogniser rec(database(), cs::RecogniseParams{});
  const cv::Mat tex = cv::imread(kObjects + "/lemonade.png");
  cv::Mat view = cs::cylinder_views(tex, 8, 20.0 * M_PI / 180.0)[3];
  const double s = static_cast<double>(st.range(0)) / view.cols;
  cv::resize(view, view, {}, s, s, cv::INTER_AREA);
  cv::Mat grey, mask;
  cv::cvtColor(view, grey, cv::COLOR_BGR2GRAY);
  mask = grey > 0;
  int known = 0;
  for (auto _ : st) {
    const cs::Recognition r = rec.recognise(view, mask, 20.0 * M_PI / 180.0);
    known += r.known && r.name == "lemonade";
    benchmark::DoNotOptimize(r);
  }
  st.counters["recognised_fraction"] = static_cast<double>(known) / static_cast<double>(st.iterations());
}
// 45 px: a can held at 0.8 m; 90: at 0.4 m.
BENCHMARK(BM_RecognitionCylinder)->Arg(45)->Arg(90)->Unit(benchmark::kMillisecond);

}  // namespace

// The daemon's allocator policy (hal/malloc_tuning.hpp), so recognition is measured as
// the daemon runs it; ATT_BENCH_DEFAULT_MALLOC=1 measures glibc's defaults instead.
int main(int argc, char** argv) {
  const char* def = std::getenv("ATT_BENCH_DEFAULT_MALLOC");
  if (def == nullptr || std::string(def) != "1") att::hal::keep_frame_buffers_on_the_heap();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
