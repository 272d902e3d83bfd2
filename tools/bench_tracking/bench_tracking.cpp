// Benchmarks (issue 4): run on one core, e.g.
//   taskset -c 1 build/<you>/tools/bench_tracking/bench_tracking --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
// Figures go to docs/eval/tracking.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdlib>
#include <map>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <random>

#include "core/people/leg_detector.hpp"
#include "core/people/synthetic_scan.hpp"
#include "core/people/torso_detector.hpp"
#include "core/tracking/person_tracker.hpp"
#include "core/verify/verifier.hpp"
#include "hal/geometry.hpp"

using namespace att;
using namespace att::core;
namespace synth = att::core::people::synth;

namespace {

// The shipped model if present, else a small forest trained on synthetic scans.
const people::LegDetector& leg_detector() {
  static const people::LegDetector det = [] {
    people::LegDetectorParams p;
    const char* env = std::getenv("ATT_BENCH_LEG_MODEL");  // e.g. a freshly trained model
    const std::string path = env ? env : ATT_BENCH_LEG_MODEL;
    std::ifstream f(path);
    if (f) return people::LegDetector(p, path);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<people::LegFeatures> x;
    std::vector<int> y;
    std::vector<people::LegCandidate> c;
    for (int i = 0; i < 60; ++i) {
      synth::World w;
      w.lines.push_back({{5, -8}, {5, 8}});
      std::vector<Eigen::Vector2d> legs;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d l(1 + 3 * u(rng), -3 + 6 * u(rng));
        w.circles.push_back({l, 0.06});
        legs.push_back(l);
      }
      people::extract_leg_candidates(p, synth::render_utm30(w, 0.01, static_cast<unsigned>(i)), c);
      for (const auto& cand : c) {
        bool pos = false;
        for (const auto& l : legs) pos = pos || (cand.centroid_m - l).norm() < 0.15;
        x.push_back(cand.features);
        y.push_back(pos);
      }
    }
    people::LegTrainParams tp;
    tp.trees = 30;
    return people::LegDetector(p, people::train_leg_model(x, y, tp));
  }();
  return det;
}

// n people walking back and forth in a room; frame k of a periodic sequence.
void people_world(int n, int k, synth::World& low, synth::World& high) {
  low = {};
  high = {};
  for (synth::World* w : {&low, &high}) {
    w->lines.push_back({{7, -7}, {7, 7}});
    w->lines.push_back({{-7, 7}, {7, 7}});
    w->lines.push_back({{-7, -7}, {7, -7}});
  }
  for (int i = 0; i < n; ++i) {
    const double ang = -2.0 + 4.0 * i / std::max(1, n - 1);
    const double r = 1.5 + 0.45 * (i % 5) + 0.4 * std::sin(0.05 * k + i);
    const Eigen::Vector2d c(r * std::cos(ang), r * std::sin(ang));
    const Eigen::Vector2d side(-std::sin(ang), std::cos(ang));
    const double stride = 0.12 * std::sin(0.4 * k + i);
    low.circles.push_back({c + 0.1 * side + stride * Eigen::Vector2d(std::cos(ang), std::sin(ang)), 0.06});
    low.circles.push_back({c - 0.1 * side - stride * Eigen::Vector2d(std::cos(ang), std::sin(ang)), 0.06});
    high.ellipses.push_back({c, 0.12, 0.22, ang});
  }
}

struct ScanSequence {
  std::vector<hal::LaserScan> low, high;
};

const ScanSequence& sequence(int n) {
  static std::map<int, ScanSequence> cache;
  auto& s = cache[n];
  if (s.low.empty()) {
    for (int k = 0; k < 126; ++k) {  // ~ one period of the motion
      synth::World lw, hw;
      people_world(n, k, lw, hw);
      s.low.push_back(synth::render_utm30(lw, 0.01, static_cast<unsigned>(k)));
      s.high.push_back(synth::render_utm30(hw, 0.01, static_cast<unsigned>(1000 + k)));
    }
  }
  return s;
}

// Detection (legs + torsos) + transform + tracking for one pair of 1081-beam scans.
void BM_DetectAndTrack(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& seq = sequence(n);
  const auto& legs = leg_detector();
  const people::TorsoDetector torso;
  const hal::RobotGeometry geo;
  const Eigen::Isometry3d low_T = geo.laser_low.transform(), high_T = geo.laser_high.transform();
  tracking::PersonTracker tracker;
  people::Detections lb, tb;
  std::size_t k = 0;
  // warm up: tracks established
  for (; k < 40; ++k) {
    tracking::to_base(legs.detect(seq.low[k % seq.low.size()]), low_T, lb);
    tracking::to_base(torso.detect(seq.high[k % seq.high.size()]), high_T, tb);
    tracker.update(hal::time_from_seconds(k * 0.025), Eigen::Isometry3d::Identity(), lb, tb);
  }
  for (auto _ : state) {
    const auto& lo = seq.low[k % seq.low.size()];
    const auto& hi = seq.high[k % seq.high.size()];
    tracking::to_base(legs.detect(lo), low_T, lb);
    tracking::to_base(torso.detect(hi), high_T, tb);
    tracker.set_leg_scan(&lo, low_T);  // free-space / occupancy evidence, as attention-eval does
    tracker.update(hal::time_from_seconds(k * 0.025), Eigen::Isometry3d::Identity(), lb, tb);
    benchmark::DoNotOptimize(tracker.size());
    ++k;
  }
  state.counters["tracks"] = static_cast<double>(tracker.size());
  state.counters["legs"] = static_cast<double>(lb.size());
  state.counters["torsos"] = static_cast<double>(tb.size());
}
BENCHMARK(BM_DetectAndTrack)->Arg(10)->Unit(benchmark::kMicrosecond);

// Tracker alone with n people (2 legs + 1 torso each): "100 tracks".
void BM_TrackOnly(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<people::Detections> legs(64), torsos(64);
  for (int k = 0; k < 64; ++k) {
    for (int i = 0; i < n; ++i) {
      const int gx = i % 10, gy = i / 10;
      const Eigen::Vector2d c(1.0 + 1.0 * gx + 0.2 * std::sin(0.1 * k + i), -5.0 + 1.0 * gy);
      people::Detection d;
      d.kind = people::Detection::Kind::kLeg;
      d.covariance_m2 = Eigen::Matrix2d::Identity() * 0.0025;
      d.confidence = 0.9;
      d.position_m = c + Eigen::Vector2d(0, 0.1);
      legs[k].push_back(d);
      d.position_m = c - Eigen::Vector2d(0, 0.1);
      legs[k].push_back(d);
      d.kind = people::Detection::Kind::kTorso;
      d.position_m = c;
      torsos[k].push_back(d);
    }
  }
  tracking::PersonTracker tracker;
  std::size_t k = 0;
  for (; k < 20; ++k) tracker.update(hal::time_from_seconds(k * 0.025), Eigen::Isometry3d::Identity(), legs[k % 64], torsos[k % 64]);
  for (auto _ : state) {
    tracker.update(hal::time_from_seconds(k * 0.025), Eigen::Isometry3d::Identity(), legs[k % 64], torsos[k % 64]);
    ++k;
  }
  state.counters["tracks"] = static_cast<double>(tracker.size());
}
BENCHMARK(BM_TrackOnly)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);

// ---- verification ----

hal::Intrinsics intrinsics() {
  hal::Intrinsics K;
  K.width = 640;
  K.height = 480;
  K.fx = K.fy = 320.0 / std::tan(30.0 * M_PI / 180.0);
  K.cx = 319.5;
  K.cy = 239.5;
  return K;
}

// A 640x480 frame with the astronaut photo (face + upper body) and Grace Hopper at two
// track positions, plus a third, empty track.
struct VerifyScene {
  hal::ColourImage image;
  Eigen::Isometry3d pose;
  people::Tracks tracks;
};

const VerifyScene& verify_scene() {
  static const VerifyScene s = [] {
    VerifyScene v;
    v.pose = hal::RobotGeometry{}.base_to_colour_optical({0, 0, 0});
    const auto K = intrinsics();
    cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(110, 120, 125));
    cv::randn(frame, cv::Scalar(110, 120, 125), cv::Scalar(25, 25, 25));  // some texture
    struct P {
      const char* file;
      cv::Rect face;  // the frontal cascade's box in the photo (measured)
      Eigen::Vector3d at;
    };
    const P photos[] = {{"astronaut.png", {177, 67, 93, 93}, {2.0, 0.45, 1.55}},
                        {"grace_hopper.jpg", {149, 100, 231, 231}, {2.6, -0.5, 1.6}}};
    std::uint32_t id = 1;
    for (const auto& p : photos) {
      cv::Mat img = cv::imread(std::string(ATT_DATA_DIR) + "/tracking/" + p.file);
      const Eigen::Vector3d o = v.pose.inverse() * p.at;
      const double face_px = K.fx * 0.16 / o.z();
      const double s = face_px / p.face.width;
      cv::Mat sc;
      cv::resize(img, sc, cv::Size(), s, s, cv::INTER_AREA);
      const int ox = static_cast<int>(K.fx * o.x() / o.z() + K.cx - s * (p.face.x + 0.5 * p.face.width));
      const int oy = static_cast<int>(K.fy * o.y() / o.z() + K.cy - s * (p.face.y + 0.5 * p.face.height));
      const cv::Rect dst = cv::Rect(ox, oy, sc.cols, sc.rows) & cv::Rect(0, 0, 640, 480);
      sc(cv::Rect(dst.x - ox, dst.y - oy, dst.width, dst.height)).copyTo(frame(dst));
      people::Track t;
      t.id = id++;
      t.position_base_m = p.at.head<2>();
      v.tracks.push_back(t);
    }
    people::Track empty;
    empty.id = id;
    empty.position_base_m = {3.5, 1.5};
    v.tracks.push_back(empty);
    v.image.intrinsics = K;
    v.image.bgr.assign(frame.data, frame.data + frame.total() * 3);
    return v;
  }();
  return s;
}

const std::string kHaar = "/usr/share/opencv4/haarcascades/";
const std::string kLbp = "/usr/share/opencv4/lbpcascades/";

// cascade: 0 = default params (LBP frontal, Haar profile, one pass per search),
// 1 = Haar frontal instead, 2 = LBP profile instead, 3 = the previous default
// (VerifierParams::exhaustive(): Haar frontal + Haar profile, all passes at every search,
// sizes 0.7-1.45, 32 px)
void use_cascades(verify::VerifierParams& p, int cascade) {
  if (cascade == 3) {
    p = verify::VerifierParams::exhaustive();
    return;
  }
  if (cascade == 1) {
    p.frontal_cascade = kHaar + "haarcascade_frontalface_default.xml";
    p.min_neighbors = 3;
  }
  if (cascade == 2) p.profile_cascade = kLbp + "lbpcascade_profileface.xml";
}
const char* cascade_label(int cascade) {
  return cascade == 0 ? "default: lbp+haar_profile, split" : cascade == 1 ? "haar+haar_profile, split"
         : cascade == 2 ? "lbp+lbp_profile, split" : "previous default: haar+haar_profile, all passes";
}

double thread_cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

// Each iteration is one frame, 33 ms after the previous one (so reverify_interval_s and
// max_tracks_per_frame act as in the daemon); tracks: the scene's, or only track `only`.
// Counters: the per-frame CPU median / 90th percentile / max (the figure is the
// median per frame; Google Benchmark's own CPU column is the mean), and the CPU per
// track search (frames that searched nothing excluded; a search is one cascade pass when
// passes are split across frames).
void run_verifier(benchmark::State& state, verify::VerifierParams p, int only = -1) {
  verify::Verifier v(p);
  const auto& s = verify_scene();
  hal::ColourImage image = s.image;
  people::Tracks tracks = s.tracks;
  if (only >= 0) tracks = {s.tracks.at(static_cast<std::size_t>(only))};
  std::vector<verify::Verification> out;
  std::vector<double> ms, search_ms;
  double faces = 0, bodies = 0, searched = 0, frames = 0, passes = 0;
  for (auto _ : state) {
    image.header.stamp += std::chrono::milliseconds(33);
    const double t0 = thread_cpu_ms();
    v.process(image, s.pose, tracks, out);
    const double dt = thread_cpu_ms() - t0;
    ms.push_back(dt);
    if (v.last_stats().regions > 0) search_ms.push_back(dt / v.last_stats().regions);
    benchmark::DoNotOptimize(out.data());
    for (const auto& x : out) (x.cue == verify::Verification::Cue::kUpperBody ? bodies : faces) += 1;
    searched += v.last_stats().regions;
    passes += v.last_stats().cascade_passes;
    frames += 1;
  }
  auto quantile = [](std::vector<double> x, double q) {
    if (x.empty()) return 0.0;
    std::sort(x.begin(), x.end());
    return x[std::min(x.size() - 1, static_cast<std::size_t>(q * static_cast<double>(x.size())))];
  };
  state.counters["face_verifications_per_frame"] = faces / std::max(1.0, frames);
  state.counters["upper_body_verifications_per_frame"] = bodies / std::max(1.0, frames);
  state.counters["tracks_searched_per_frame"] = searched / std::max(1.0, frames);
  state.counters["passes_per_frame"] = passes / std::max(1.0, frames);
  state.counters["frame_cpu_median_ms"] = quantile(ms, 0.5);
  state.counters["frame_cpu_p90_ms"] = quantile(ms, 0.9);
  state.counters["frame_cpu_max_ms"] = quantile(ms, 1.0);
  state.counters["search_cpu_median_ms"] = quantile(search_ms, 0.5);
}

// Every track searched in every frame (no skipping, no cap): the cost the bounds avoid.
// Arg: upper body 0 none, 1 haar, 2 hog.
void BM_VerifyPatches(benchmark::State& state) {
  verify::VerifierParams p;
  p.upper_body_detector = state.range(0) == 0 ? "none" : state.range(0) == 1 ? "haar" : "hog";
  p.reverify_interval_s = 0;
  p.max_tracks_per_frame = 0;
  run_verifier(state, p);
  state.SetLabel(p.upper_body_detector + ", all 3 tracks every frame");
}
BENCHMARK(BM_VerifyPatches)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The daemon's case: default params (reverify_interval_s, max_tracks_per_frame), a
// 30 Hz stream of frames of the scene (two faces, one empty track). Arg: cascades (see use_cascades).
void BM_VerifyBounded(benchmark::State& state) {
  verify::VerifierParams p;
  use_cascades(p, static_cast<int>(state.range(0)));
  run_verifier(state, p);
  state.SetLabel(cascade_label(static_cast<int>(state.range(0))));
}
// 150 frames = a 5 s stream: several reverify_interval_s cycles, not only the first frames.
BENCHMARK(BM_VerifyBounded)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Iterations(150)->Unit(benchmark::kMillisecond);

// One track searched per frame, never skipped: the unit of the bounded cost.
// Args: track (0 astronaut at 2 m, 1 Grace Hopper at 2.6 m, 2 no face at 3.8 m), cascades.
void BM_VerifyOneTrack(benchmark::State& state) {
  verify::VerifierParams p;
  use_cascades(p, static_cast<int>(state.range(1)));
  p.reverify_interval_s = 0;
  p.upper_body_detector = "none";
  run_verifier(state, p, static_cast<int>(state.range(0)));
  state.SetLabel(cascade_label(static_cast<int>(state.range(1))));
}
BENCHMARK(BM_VerifyOneTrack)->ArgsProduct({{0, 1, 2}, {0, 3}})->Unit(benchmark::kMillisecond);

// The comparison: face cascades (frontal + profile + mirrored profile when no frontal
// face) over the whole frame. Arg: cascades.
void BM_VerifyFacesWholeFrame(benchmark::State& state) {
  verify::VerifierParams p;
  use_cascades(p, static_cast<int>(state.range(0)));
  p.face_search = "frame";
  p.upper_body_detector = "none";
  run_verifier(state, p);
  state.SetLabel(cascade_label(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_VerifyFacesWholeFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Upper-body cascade over the whole frame (what the patch avoids).
void BM_UpperBodyCascadeWholeFrame(benchmark::State& state) {
  cv::CascadeClassifier cc("/usr/share/opencv4/haarcascades/haarcascade_upperbody.xml");
  const auto& s = verify_scene();
  const cv::Mat bgr(480, 640, CV_8UC3, const_cast<std::uint8_t*>(s.image.bgr.data()));
  cv::Mat g;
  std::vector<cv::Rect> r;
  for (auto _ : state) {
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(g, g);
    cc.detectMultiScale(g, r, 1.1, 3, 0, cv::Size(22, 18));
    benchmark::DoNotOptimize(r.data());
  }
}
BENCHMARK(BM_UpperBodyCascadeWholeFrame)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one OpenCV thread: figures are the cost on one core
  benchmark::AddCustomContext("opencv_threads", std::to_string(cv::getNumThreads()));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
