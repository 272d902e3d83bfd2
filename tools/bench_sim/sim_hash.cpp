// sim_hash: FNV-1a hashes of rendered frames, to check that a renderer change is bit for
// bit identical. Prints (stdout) one line per set:
//   room colour H tof H modern H   colour, SR4000 and modern ToF frames of the bench room
//                                 (63 primitives, three people) over 36 camera poses
//   lockstep H laser H tof H colour H
//                                 every sample (lasers, ToF depth + amplitude, colour) of a
//                                 3 s lockstep run of SCENARIO (only with a SCENARIO
//                                 argument), then each sensor's samples alone
// Usage: sim_hash [SCENARIO.yaml [--lockstep-only]]
// Compare the lines before and after a change built against the same world code.
#include <cstdio>
#include <cstring>
#include <string>

#include <cmath>

#include "drivers/sim/raycast.hpp"
#include "drivers/sim/lockstep.hpp"
#include "drivers/sim/render.hpp"
#include "drivers/sim/world.hpp"
#include "tools/bench_render/bench_room.hpp"

namespace {

using namespace att::bench_room;  // the room, its people and pose(); Scene, Vector3d

std::uint64_t fnv(const void* p, std::size_t n, std::uint64_t h) {
  const unsigned char* c = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  return h;
}
}  // namespace
// h: every sample in order (the figure in docs/eval/sim.md); hl, ht, hc: lasers, ToF,
// colour alone (which sensor changed: laser/people code vs the image renderers).
struct V : att::sim::LockstepVisitor {
  std::uint64_t h = 1469598103934665603ull, hl = h, ht = h, hc = h;
  void on_tof(const att::hal::TofFrame& f) override {
    h = fnv(f.depth_m.data(), f.depth_m.size()*4, h); h = fnv(f.amplitude.data(), f.amplitude.size()*4, h);
    ht = fnv(f.depth_m.data(), f.depth_m.size()*4, ht); ht = fnv(f.amplitude.data(), f.amplitude.size()*4, ht);
  }
  void on_colour(const att::hal::ColourImage& f) override {
    h = fnv(f.bgr.data(), f.bgr.size(), h);
    hc = fnv(f.bgr.data(), f.bgr.size(), hc);
  }
  void on_laser(int, const att::hal::LaserScan& s) override {
    h = fnv(s.ranges_m.data(), s.ranges_m.size()*4, h);
    hl = fnv(s.ranges_m.data(), s.ranges_m.size()*4, hl);
  }
};
int main(int argc, char** argv) {
  if (argc > 1 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("usage: sim_hash [SCENARIO.yaml [--lockstep-only]]\n"
                "FNV-1a hashes of bench-room frames (36 poses per camera) and of a 3 s lockstep run\n");
    return 0;
  }
  const Scene scene = make_room();
  if (argc <= 2) {
  std::uint64_t hc = 1469598103934665603ull, ht = hc, hm = hc;
  att::sim::TofProfile sr; att::sim::TofProfile mo; mo.width = 512; mo.height = 424; mo.hfov_deg = 70; mo.vfov_deg = 60; att::sim::ColourProfile cp;
  att::hal::TofFrame f; att::hal::ColourImage img;
  int k = 0;
  for (double x : {0.0, 1.0, -2.0}) for (double yaw : {0.0, 0.7, 2.5, -1.2}) for (double tilt : {0.1, 0.6, -0.3}) {
    Eigen::Matrix3d body_R_optical; body_R_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(Vector3d(x, 0.2 * x, 1.25));
    T.rotate(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
    T.rotate(Eigen::AngleAxisd(tilt, Vector3d::UnitY()));
    T.rotate(body_R_optical);
    att::sim::render_colour(scene, T, cp, ++k, img); hc = fnv(img.bgr.data(), img.bgr.size(), hc);
    att::sim::render_tof(scene, T, sr, ++k, f); ht = fnv(f.depth_m.data(), f.depth_m.size()*4, ht); ht = fnv(f.amplitude.data(), f.amplitude.size()*4, ht);
    if (k % 5 == 0) { att::sim::render_tof(scene, T, mo, ++k, f); hm = fnv(f.depth_m.data(), f.depth_m.size()*4, hm); hm = fnv(f.amplitude.data(), f.amplitude.size()*4, hm); }
  }
  std::printf("room colour %016llx tof %016llx modern %016llx\n", (unsigned long long)hc, (unsigned long long)ht, (unsigned long long)hm);
  }
  if (argc > 1) {
    att::sim::World w(att::sim::load_scenario(argv[1]), att::hal::RobotGeometry{}, att::sim::SensorProfiles{});
    att::sim::LockstepOptions o; o.duration_s = 3.0;
    att::sim::Lockstep ls(w, o); V v; ls.run(v);
    std::printf("lockstep %016llx laser %016llx tof %016llx colour %016llx\n", (unsigned long long)v.h,
                (unsigned long long)v.hl, (unsigned long long)v.ht, (unsigned long long)v.hc);
  }
}
