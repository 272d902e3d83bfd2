#pragma once
// The renderer benchmarks' furnished room (8 x 6 m, table, chairs, shelf, three people
// of primitives): used by bench_render (speed) and by tools/bench_sim/sim_hash (the
// bit-exactness hashes of renderer changes), so both look at the same frames.
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>

#include "drivers/sim/scene.hpp"

namespace att::bench_room {

using att::sim::Box;
using att::sim::Cylinder;
using att::sim::Ellipsoid;
using att::sim::Scene;
using Eigen::Vector3d;

inline Eigen::Isometry3d pose(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Vector3d(x, y, z));
  T.rotate(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
  return T;
}

inline void add_box(Scene& s, const Eigen::Isometry3d& T, const Vector3d& half, att::sim::Bgr c, float refl,
             const att::sim::Texture* tex = nullptr) {
  Box b;
  b.pose = T;
  b.half_extents_m = half;
  b.material.colour = c;
  b.material.reflectivity = refl;
  b.material.texture = tex;
  s.boxes.push_back(b);
}

inline void add_cyl(Scene& s, const Vector3d& a, const Vector3d& b, double r, bool capsule, att::sim::Bgr c,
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

inline const att::sim::Texture& checker_texture() {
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
inline void add_person(Scene& s, double x, double y, double yaw, double height, att::sim::Bgr shirt) {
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

inline Scene make_room() {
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

}  // namespace att::bench_room
