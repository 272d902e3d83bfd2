#pragma once
// The contract between the simulated world (world.cpp: people, room, robot) and the
// image renderers (render_*.cpp): at one instant the world is flattened into a list of
// primitives in the WORLD frame (x, y on the floor, z up, metres). Renderers ray-cast
// or rasterise these; the laser renderer intersects them with its scan plane.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace att::sim {

struct Bgr {
  std::uint8_t b = 128, g = 128, r = 128;
};

/// A texture (8-bit BGR) shared between primitives; owned by the World.
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;  // row-major
};

struct Material {
  Bgr colour;                   ///< base colour (used where there is no texture)
  float reflectivity = 0.5f;    ///< near-infrared reflectivity 0..1 (ToF amplitude, laser intensity)
  const Texture* texture = nullptr;  ///< optional; see each primitive for the mapping
};

/// Oriented box. pose: box frame -> world; the box spans [-half, +half] in its frame.
/// Texture: mapped onto each side face, (u,v) over the face.
struct Box {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents_m{0.1, 0.1, 0.1};
  Material material;
};

/// Finite cylinder or capsule between two points. Texture: u around the axis, v along it.
struct Cylinder {
  Eigen::Vector3d a_m{0, 0, 0};
  Eigen::Vector3d b_m{0, 0, 1};
  double radius_m = 0.05;
  bool capped_spheres = false;  ///< true = capsule (limbs, fingers)
  Material material;
  /// Where the texture's centre (u = 0.5) faces, projected orthogonal to the axis; the
  /// seam faces the other way. A held can turns its label with the hand.
  Eigen::Vector3d texture_front{1, 0, 0};
};

/// Ellipsoid (torso, head). pose: ellipsoid frame -> world, radii along its x, y, z.
/// If face_texture is set, the head's face photo is projected along the ellipsoid's +x
/// axis onto the front half (frontal face), or the profile photo onto a side, as the
/// World chose; the back shows hair colour (material.colour).
struct Ellipsoid {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d radii_m{0.1, 0.1, 0.1};
  Material material;
  const Texture* face_texture = nullptr;
  /// Portion of the ellipsoid's front (+x) mapped with face_texture: the face photo's
  /// crop spans this many metres across (y) and up (z) on the ellipsoid.
  double face_width_m = 0.16;
  double face_height_m = 0.22;
  Bgr skin{150, 170, 210};
};

struct Light {
  Eigen::Vector3d direction{-0.3, 0.2, -1.0};  ///< direction the light travels (world)
  double ambient = 0.45;   ///< 0..1
  double diffuse = 0.55;   ///< 0..1
};

struct Scene {
  std::vector<Box> boxes;            ///< walls, floor slab, furniture, objects
  std::vector<Cylinder> cylinders;   ///< table/chair legs, limbs, cylindrical objects
  std::vector<Ellipsoid> ellipsoids; ///< torsos, heads
  Light light;
  bool has_floor = true;             ///< infinite floor plane z = 0
  Material floor_material{{90, 110, 130}, 0.3f, nullptr};
};

}  // namespace att::sim
