// Google Benchmark suite of the pointing pipeline (issue 5): the per-frame pipeline at
// 176x144 (SR4000-like) and 512x424 with the head tracked (no face detection) and with
// face detection, and the body region growing against PCL's generic Euclidean
// clustering on the same frames. Frames: synthetic (analytic body, 3x3 supersampled
// mixed pixels, 5 mm noise). BM_PopulationPoint runs simulated frames of a whole point
// action (drivers/sim, rendered once before timing) per distance bin of the population
// (issue 15) and the slow case of the issue (a broad, dark, left-handed 1.94 m person
// 2.6 m away, 0.7 m off the axis).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/pointing/body.hpp"
#include "core/pointing/pointing_pipeline.hpp"
#include "core/pointing/testing/synthetic.hpp"
#include "drivers/sim/rooms.hpp"
#include "tools/bench_pointing/experiment.hpp"

#ifdef ATT_HAVE_PCL
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#endif

namespace {

namespace cp = att::core::pointing;
namespace ts = att::core::pointing::testing;

struct Frame {
  att::hal::TofFrame tof;
  Eigen::Isometry3d pose;
  Eigen::Vector3d eye;
};

const Frame& frame(int w) {
  static Frame small, large;
  Frame& f = w == 176 ? small : large;
  if (f.tof.depth_m.empty()) {
    ts::SynthScene s;
    ts::SynthPerson p;
    p.arm_dir = Eigen::Vector3d(-0.6, 0.7, 0.15);
    ts::add_person(s, p);
    const auto in = w == 176 ? ts::intrinsics(176, 144, 43.6, 34.6) : ts::intrinsics(512, 424, 70, 60);
    ts::render(s, in, f.tof, 0.005);
    f.pose = ts::camera_pose(s);
    f.eye = p.eye;
  }
  return f;
}

void BM_PipelineTracked(benchmark::State& st) {
  const Frame& f = frame(static_cast<int>(st.range(0)));
  cp::PointingPipeline pp(cp::PointingParams{}, cp::PhaseHmm::default_model(), cp::CascadePaths{});
  pp.seed_head(f.eye, f.pose);
  att::hal::TofFrame tof = f.tof;
  double t = 0;
  for (auto _ : st) {
    tof.header.stamp = att::hal::time_from_seconds(t += 1.0 / 30);
    benchmark::DoNotOptimize(pp.process(tof, f.pose));
  }
  st.counters["arm_ok"] = pp.last().arm_ok ? 1 : 0;
  st.counters["face_runs"] = static_cast<double>(pp.face_detector_runs());
}
BENCHMARK(BM_PipelineTracked)->Arg(176)->Arg(512)->Unit(benchmark::kMicrosecond);

void BM_PipelineFaceDetection(benchmark::State& st) {
  // The head is forgotten before every frame, so the cascades (frontal, profile,
  // mirrored profile on the upsampled amplitude image) run every time.
  const Frame& f = frame(static_cast<int>(st.range(0)));
  cp::PointingPipeline pp(cp::PointingParams{}, cp::PhaseHmm::default_model(), cp::default_cascades());
  att::hal::TofFrame tof = f.tof;
  double t = 0;
  for (auto _ : st) {
    pp.reset();
    tof.header.stamp = att::hal::time_from_seconds(t += 1.0 / 30);
    benchmark::DoNotOptimize(pp.process(tof, f.pose));
  }
  st.counters["face_runs"] = static_cast<double>(pp.face_detector_runs());
}
BENCHMARK(BM_PipelineFaceDetection)->Arg(176)->Arg(512)->Unit(benchmark::kMicrosecond);

Eigen::Vector3f up_of(const Frame& f) {
  return (f.pose.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
}

void BM_RegionGrowing(benchmark::State& st) {
  const Frame& f = frame(static_cast<int>(st.range(0)));
  cp::Cloud c;
  cp::make_cloud(f.tof, c);
  cp::BodySegmenter seg;
  cp::BodyResult r;
  const Eigen::Vector3f head = (f.pose.inverse() * f.eye).cast<float>();
  for (auto _ : st) {
    seg.segment(c, f.tof.intrinsics, head, up_of(f), r);
    benchmark::DoNotOptimize(r.body_points);
  }
  st.counters["body_points"] = r.body_points;
}
BENCHMARK(BM_RegionGrowing)->Arg(176)->Arg(512)->Unit(benchmark::kMicrosecond);

#ifdef ATT_HAVE_PCL
void BM_PclEuclideanClustering(benchmark::State& st) {
  // The same job with PCL's generic clustering: crop to the upper-body box, Euclidean
  // clustering (same 3D step, kd-tree), take the cluster containing the head point.
  const Frame& f = frame(static_cast<int>(st.range(0)));
  cp::Cloud c;
  cp::make_cloud(f.tof, c);
  const Eigen::Vector3f head = (f.pose.inverse() * f.eye).cast<float>();
  const Eigen::Vector3f up = up_of(f);
  const cp::BodyParams bp;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  std::size_t body = 0;
  for (auto _ : st) {
    pc->clear();
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      if (!c.valid[i]) continue;
      const Eigen::Vector3f d = c.points[i] - head;
      const float dz = d.dot(up);
      if (dz < -bp.below_head_m || dz > bp.above_head_m || (d - dz * up).norm() > bp.horizontal_m * 1.41421356f) continue;
      pc->push_back(pcl::PointXYZ(c.points[i].x(), c.points[i].y(), c.points[i].z()));
    }
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(pc);
    std::vector<pcl::PointIndices> clusters;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(bp.grow_max_step_m);
    ec.setMinClusterSize(10);
    ec.setSearchMethod(tree);
    ec.setInputCloud(pc);
    ec.extract(clusters);
    body = 0;
    float best = 1e9f;
    for (const auto& cl : clusters)
      for (int idx : cl.indices) {
        const auto& q = (*pc)[static_cast<std::size_t>(idx)];
        const float d = (Eigen::Vector3f(q.x, q.y, q.z) - head).norm();
        if (d < best) {
          best = d;
          body = cl.indices.size();
        }
      }
    benchmark::DoNotOptimize(body);
  }
  st.counters["body_points"] = static_cast<double>(body);
}
BENCHMARK(BM_PclEuclideanClustering)->Arg(176)->Arg(512)->Unit(benchmark::kMicrosecond);
#endif

// ---- simulated frames of one point action (population bins) ----

struct SimCase {
  double distance_m = 2.0, lateral_m = 0.3, height_m = 1.75, girth = 1.0;
  bool right_handed = true;
  float reflectivity = 0.5f;
  std::string tof = "sr4000";
};

struct SimFrames {
  std::vector<att::hal::TofFrame> frames;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> heads;  ///< true head centre per frame (odom = world)
};

// 1 s standing, then a point action across the body at a target 1.2 m high: 30 frames of
// rest, the preparation, the hold and the retraction (~3.7 s at 30 Hz). The head aims
// at the person between face and chest, as the gaze does in gesture mode.
SimFrames sim_frames(const SimCase& c) {
  namespace sim = att::sim;
  sim::Scenario sc = sim::plain_room("bench", 7, -1.5, c.distance_m + 2.0, 3.5);
  const Eigen::Vector2d P(c.distance_m, c.lateral_m);
  const double yaw = std::atan2(-P.y(), -P.x());
  const Eigen::Vector2d f(std::cos(yaw), std::sin(yaw)), l(-f.y(), f.x());
  const Eigen::Vector2d t = P + 1.2 * f + (c.right_handed ? 1.5 : -1.5) * l;  // across the body
  sc.targets.push_back({"t", Eigen::Vector3d(t.x(), t.y(), 1.2)});
  sim::PersonSpec p;
  p.name = "bench";
  p.height_m = c.height_m;
  p.girth_scale = c.girth;
  p.shoulder_width_m = std::clamp(0.245 * c.height_m * (0.8 + 0.2 * c.girth), 0.32, 0.56);
  p.right_handed = c.right_handed;
  p.clothing_reflectivity = c.reflectivity;
  p.start_m = P;
  p.start_yaw_rad = yaw;
  sim::Action st;
  st.kind = sim::Action::Kind::kStand;
  st.duration_s = 1.0;
  p.script.push_back(st);
  sim::Action pt;
  pt.kind = sim::Action::Kind::kPoint;
  pt.target = "t";
  pt.preparation_s = 0.8;
  pt.hold_s = 1.2;
  pt.retraction_s = 0.8;
  p.script.push_back(pt);
  p.script.push_back(st);
  sc.people.push_back(p);
  sc.duration_s = 6;
  att::hal::RobotGeometry g;
  sim::World w(sc, g, att::pointing_eval::sensors_for(c.tof, att::pointing_eval::kPointingTofAmplitudeMin));
  const auto q = sim::aim_tof_at(g, Eigen::Vector3d(P.x(), P.y(), 0.80 * c.height_m));
  SimFrames out;
  out.pose = g.base_to_tof_optical(q);
  for (int k = 0; k < 110; ++k) {
    const att::hal::Time ts = w.stamp_at(0.5 + k / 30.0);
    att::hal::TofFrame fr;
    w.render_tof(ts, q, static_cast<std::uint64_t>(k), fr);
    out.frames.push_back(std::move(fr));
    for (const auto& pt_ : w.ground_truth(ts).persons) out.heads.push_back(pt_.head_m);
  }
  return out;
}

void run_sim_case(benchmark::State& st, const SimCase& c) {
  SimFrames sf = sim_frames(c);
  cp::PointingPipeline pp(cp::PointingParams{}, cp::PhaseHmm::default_model(), cp::CascadePaths{});
  std::size_t k = 0;
  long arms = 0, frames = 0, reseeds = 0;
  double t = 0;
  for (auto _ : st) {
    if (!pp.last().head.valid || k == 0) {
      // the cascades are not timed here (BM_PipelineFaceDetection); a lost head is re-seeded
      pp.seed_head(sf.heads[k], sf.pose);
      ++reseeds;
    }
    att::hal::TofFrame& f = sf.frames[k];
    f.header.stamp = att::hal::time_from_seconds(t += 1.0 / 30);  // time runs on over the cycles
    benchmark::DoNotOptimize(pp.process(f, sf.pose));
    arms += pp.last().arm_ok ? 1 : 0;
    ++frames;
    k = (k + 1) % sf.frames.size();
  }
  st.counters["arm_rate"] = frames ? static_cast<double>(arms) / static_cast<double>(frames) : 0;
  st.counters["reseeds"] = static_cast<double>(reseeds);
}

// Arg 0: distance in decimetres (the middle of each 0.5 m bin), arg 1: 0 = SR4000, 1 = 512 x 424.
void BM_PopulationPoint(benchmark::State& st) {
  SimCase c;
  c.distance_m = static_cast<double>(st.range(0)) / 100.0;
  c.tof = st.range(1) ? "modern" : "sr4000";
  run_sim_case(st, c);
}
BENCHMARK(BM_PopulationPoint)
    ->ArgsProduct({{125, 175, 225, 275, 325, 375}, {0}})
    ->Args({425, 1})
    ->Args({225, 1})
    ->Unit(benchmark::kMicrosecond);

// The slow case: 1.94 m, broad (girth 1.4), left-handed, dark clothes (0.18),
// 2.6 m away and 0.7 m off the axis.
void BM_PopulationBroadDarkOffAxis(benchmark::State& st) {
  SimCase c;
  c.distance_m = 2.5;
  c.lateral_m = 0.7;
  c.height_m = 1.94;
  c.girth = 1.4;
  c.right_handed = false;
  c.reflectivity = 0.18f;
  c.tof = st.range(0) ? "modern" : "sr4000";
  run_sim_case(st, c);
}
BENCHMARK(BM_PopulationBroadDarkOffAxis)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
