// sim_hash: FNV-1a hashes of rendered frames, to check that a renderer change is bit for
// bit identical. Prints (stdout) one line per set:
//   room colour H tof H modern H   colour, SR4000 and modern ToF frames of the bench room
//                                 (63 primitives, three people) over 36 camera poses
//   lockstep H                    every sample (lasers, ToF depth + amplitude, colour) of a
//                                 3 s lockstep run of SCENARIO (only with a SCENARIO argument)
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

namespace {

using att::sim::Box;
using att::sim::Cylinder;
using att::sim::Ellipsoid;
using att::sim::Scene;
using Eigen::Vector3d;

Eigen::Isometry3d pose(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Vector3d(x, y, z));
  T.rotate(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
  return T;
}

void add_box(Scene& s, const Eigen::Isometry3d& T, const Vector3d& half, att::sim::Bgr c, float refl,
             const att::sim::Texture* tex = nullptr) {
  Box b;
  b.pose = T;
  b.half_extents_m = half;
  b.material.colour = c;
  b.material.reflectivity = refl;
  b.material.texture = tex;
  s.boxes.push_back(b);
}

void add_cyl(Scene& s, const Vector3d& a, const Vector3d& b, double r, bool capsule, att::sim::Bgr c,
             float refl) {
  Cylinder cy;
  cy.a_m = a;
  cy.b_m = b;
  cy.radius_m = r;
  cy.capped_spheres = capsule;
  cy.material.colour = c;
  cy.material.reflectivity = refl;
  s.cylinders.push_back(cy);
}

const att::sim::Texture& checker_texture() {
  static const att::sim::Texture t = [] {
    att::sim::Texture tex;
    tex.width = 96;
    tex.height = 128;
    tex.bgr.resize(static_cast<std::size_t>(tex.width) * tex.height * 3);
    for (int y = 0; y < tex.height; ++y)
      for (int x = 0; x < tex.width; ++x)
        for (int c = 0; c < 3; ++c)
          tex.bgr[(static_cast<std::size_t>(y) * tex.width + x) * 3 + c] =
              static_cast<std::uint8_t>(((x / 8 + y / 8) % 2) ? 200 : 40 + 30 * c);
    return tex;
  }();
  return t;
}

// One articulated person (12 primitives), facing yaw, standing at (x, y).
void add_person(Scene& s, double x, double y, double yaw, double height, att::sim::Bgr shirt) {
  const double k = height / 1.75;
  const Eigen::Isometry3d base = pose(x, y, 0, yaw);
  auto P = [&](double px, double py, double pz) { return Vector3d(base * Vector3d(px * k, py * k, pz * k)); };
  const att::sim::Bgr trousers{60, 40, 30}, skin{150, 170, 210};
  add_cyl(s, P(0.05, 0.1, 0.08), P(0, 0.1, 0.9), 0.07 * k, true, trousers, 0.4f);
  add_cyl(s, P(-0.05, -0.1, 0.08), P(0, -0.1, 0.9), 0.07 * k, true, trousers, 0.4f);
  Ellipsoid torso;
  torso.pose = base * pose(0, 0, 1.22 * k);
  torso.radii_m = Vector3d(0.13, 0.21, 0.33) * k;
  torso.material.colour = shirt;
  torso.material.reflectivity = 0.5f;
  s.ellipsoids.push_back(torso);
  Ellipsoid head;
  head.pose = base * pose(0, 0, 1.64 * k);
  head.radii_m = Vector3d(0.1, 0.08, 0.115) * k;
  head.material.colour = {30, 40, 50};
  head.material.reflectivity = 0.45f;
  head.face_texture = &checker_texture();
  s.ellipsoids.push_back(head);
  // right arm pointing forward, left arm hanging
  add_cyl(s, P(0, -0.22, 1.45), P(0.15, -0.25, 1.25), 0.045 * k, true, shirt, 0.5f);
  add_cyl(s, P(0.15, -0.25, 1.25), P(0.42, -0.27, 1.35), 0.04 * k, true, skin, 0.55f);
  add_cyl(s, P(0.42, -0.27, 1.35), P(0.5, -0.28, 1.38), 0.012 * k, true, skin, 0.55f);
  add_cyl(s, P(0, 0.22, 1.45), P(0.02, 0.24, 1.15), 0.045 * k, true, shirt, 0.5f);
  add_cyl(s, P(0.02, 0.24, 1.15), P(0.05, 0.25, 0.88), 0.04 * k, true, skin, 0.55f);
  Ellipsoid hand;
  hand.pose = base * pose(0.05 * k, 0.25 * k, 0.82 * k);
  hand.radii_m = Vector3d(0.03, 0.02, 0.05) * k;
  hand.material.colour = skin;
  s.ellipsoids.push_back(hand);
  add_cyl(s, P(0.12, 0.0, 1.45), P(0.12, 0.0, 1.45), 0.0, false, shirt, 0.5f);  // degenerate (robustness)
  add_cyl(s, P(-0.02, 0.0, 1.5), P(-0.02, 0.0, 1.58), 0.05 * k, false, skin, 0.55f);  // neck
}

Scene make_room() {
  Scene s;
  const att::sim::Bgr wall{200, 205, 210};
  // 8 x 6 m room, 2.6 m high, walls 0.1 m thick.
  add_box(s, pose(4.0, 0, 1.3), Vector3d(0.05, 3.0, 1.3), wall, 0.7f);
  add_box(s, pose(-4.0, 0, 1.3), Vector3d(0.05, 3.0, 1.3), wall, 0.7f);
  add_box(s, pose(0, 3.0, 1.3), Vector3d(4.0, 0.05, 1.3), wall, 0.7f);
  add_box(s, pose(0, -3.0, 1.3), Vector3d(4.0, 0.05, 1.3), wall, 0.7f);
  // table with four legs and two objects on it
  add_box(s, pose(2.5, 1.5, 0.73), Vector3d(0.4, 0.6, 0.02), {40, 80, 120}, 0.4f);
  for (int i = 0; i < 4; ++i) {
    const double lx = 2.5 + ((i & 1) ? 0.35 : -0.35), ly = 1.5 + ((i & 2) ? 0.55 : -0.55);
    add_cyl(s, Vector3d(lx, ly, 0), Vector3d(lx, ly, 0.71), 0.025, false, {30, 30, 30}, 0.3f);
  }
  add_box(s, pose(2.4, 1.3, 0.85, 0.4), Vector3d(0.04, 0.04, 0.1), {0, 0, 200}, 0.6f, &checker_texture());
  add_cyl(s, Vector3d(2.6, 1.7, 0.75), Vector3d(2.6, 1.7, 0.95), 0.04, false, {0, 180, 0}, 0.6f);
  // two chairs: seat, back, four legs
  for (int c = 0; c < 2; ++c) {
    const double cx = 1.8 + 0.9 * c, cy = -1.8;
    add_box(s, pose(cx, cy, 0.45), Vector3d(0.22, 0.22, 0.02), {50, 50, 140}, 0.4f);
    add_box(s, pose(cx + 0.2, cy, 0.7), Vector3d(0.02, 0.22, 0.25), {50, 50, 140}, 0.4f);
    for (int i = 0; i < 4; ++i) {
      const double lx = cx + ((i & 1) ? 0.19 : -0.19), ly = cy + ((i & 2) ? 0.19 : -0.19);
      add_cyl(s, Vector3d(lx, ly, 0), Vector3d(lx, ly, 0.43), 0.015, false, {30, 30, 30}, 0.3f);
    }
  }
  // shelf: frame and three boards against the left wall
  add_box(s, pose(1.0, 2.8, 0.9), Vector3d(0.5, 0.15, 0.9), {60, 90, 110}, 0.45f);
  for (int i = 0; i < 3; ++i) add_box(s, pose(1.0, 2.62, 0.4 + 0.5 * i), Vector3d(0.48, 0.03, 0.015), {80, 120, 140}, 0.45f);
  // three people in front of the robot
  add_person(s, 2.0, 0.3, M_PI, 1.75, {60, 60, 160});
  add_person(s, 2.8, -0.8, M_PI * 0.8, 1.6, {160, 60, 60});
  add_person(s, 3.3, 1.0, -M_PI * 0.7, 1.9, {60, 160, 60});
  return s;
}

std::uint64_t fnv(const void* p, std::size_t n, std::uint64_t h) {
  const unsigned char* c = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  return h;
}
}  // namespace
struct V : att::sim::LockstepVisitor {
  std::uint64_t h = 1469598103934665603ull;
  void on_tof(const att::hal::TofFrame& f) override { h = fnv(f.depth_m.data(), f.depth_m.size()*4, h); h = fnv(f.amplitude.data(), f.amplitude.size()*4, h); }
  void on_colour(const att::hal::ColourImage& f) override { h = fnv(f.bgr.data(), f.bgr.size(), h); }
  void on_laser(int, const att::hal::LaserScan& s) override { h = fnv(s.ranges_m.data(), s.ranges_m.size()*4, h); }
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
    std::printf("lockstep %016llx\n", (unsigned long long)v.h);
  }
}
