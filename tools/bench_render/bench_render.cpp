// Benchmarks of the image renderers on a furnished room with three people (built here
// from primitives, so the figures do not depend on the scenario loader):
//   BM_RenderColour    640 x 480 colour camera
//   BM_RenderTofSr4000 176 x 144 SR4000 profile
//   BM_RenderTofModern 512 x 424 modern ToF profile
//   BM_CasterPrepare   per-frame setup only (projection, tile lists)
// The sensor set's budget (5x real time, one core): 30 colour + 30 ToF frames per
// simulated second must leave room for the lasers and the world, i.e. colour well under
// 5 ms and SR4000 around 1-2 ms.
#include <benchmark/benchmark.h>

#include <cmath>

#include "drivers/sim/raycast.hpp"
#include "drivers/sim/render.hpp"
#include "tools/bench_render/bench_room.hpp"

namespace {

using namespace att::bench_room;  // the room, its people and pose(); Scene, Vector3d

// Robot camera at 1.25 m, 0 m, looking along +x, slightly down.
Eigen::Isometry3d camera_pose() {
  Eigen::Matrix3d body_R_optical;
  body_R_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Vector3d(0, 0, 1.25));
  T.rotate(Eigen::AngleAxisd(0.1, Vector3d::UnitY()));
  T.rotate(body_R_optical);
  return T;
}

void BM_RenderColour(benchmark::State& state) {
  const Scene scene = make_room();
  const Eigen::Isometry3d T = camera_pose();
  att::sim::ColourProfile p;
  att::hal::ColourImage img;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    att::sim::render_colour(scene, T, p, seed++, img);
    benchmark::DoNotOptimize(img.bgr.data());
  }
  state.counters["primitives"] = static_cast<double>(scene.boxes.size() + scene.cylinders.size() + scene.ellipsoids.size());
}
BENCHMARK(BM_RenderColour)->Unit(benchmark::kMillisecond);

void BM_RenderTof(benchmark::State& state, const att::sim::TofProfile& p) {
  const Scene scene = make_room();
  const Eigen::Isometry3d T = camera_pose();
  att::hal::TofFrame f;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    att::sim::render_tof(scene, T, p, seed++, f);
    benchmark::DoNotOptimize(f.depth_m.data());
  }
}
att::sim::TofProfile modern() {
  att::sim::TofProfile p;
  p.width = 512;
  p.height = 424;
  p.hfov_deg = 70;
  p.vfov_deg = 60;
  return p;
}
BENCHMARK_CAPTURE(BM_RenderTof, Sr4000, att::sim::TofProfile{})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderTof, Modern, modern())->Unit(benchmark::kMillisecond);

void BM_CasterPrepare(benchmark::State& state) {
  const Scene scene = make_room();
  const Eigen::Isometry3d T = camera_pose();
  att::hal::Intrinsics K;
  K.width = 640;
  K.height = 480;
  K.fx = K.fy = 554.3;
  K.cx = 319.5;
  K.cy = 239.5;
  att::sim::ImageCaster c;
  for (auto _ : state) {
    c.prepare(scene, T, K);
    benchmark::ClobberMemory();
  }
  state.counters["candidates_per_tile"] = c.mean_candidates_per_tile();
}
BENCHMARK(BM_CasterPrepare)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
