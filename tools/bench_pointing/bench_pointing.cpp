// Google Benchmark suite of the pointing pipeline (issue 5): the per-frame pipeline at
// 176x144 (SR4000-like) and 512x424 with the head tracked (no face detection) and with
// face detection, and the body region growing against PCL's generic Euclidean
// clustering on the same frames. Frames: synthetic (analytic body, 3x3 supersampled
// mixed pixels, 5 mm noise) so the suite does not depend on the simulator.
#include <benchmark/benchmark.h>

#include "core/pointing/body.hpp"
#include "core/pointing/pointing_pipeline.hpp"
#include "core/pointing/testing/synthetic.hpp"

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

}  // namespace

BENCHMARK_MAIN();
