#pragma once
// Ray-primitive intersection for the simulator's image renderers (render_tof.cpp,
// render_colour.cpp), in two layers:
//
//  1. A reference API in double precision, world frame: intersect(Box|Cylinder|
//     Ellipsoid|floor|Scene, Ray, ...) -> Hit with point, outward unit normal, texture
//     (u, v) and material. Used by tests and by anything that needs one ray.
//  2. ImageCaster: the renderers' accelerated path. It prepares every primitive once per
//     frame in float (camera origin and the pixel->direction map expressed in the
//     primitive's canonical frame), projects each primitive's bounding box into the
//     image, builds per-tile (16-row bands) candidate lists and tests each pixel only
//     against its tile's candidates. Both layers share the same local-frame
//     intersection code (templates below), so they agree.
//
// Units: metres. A ray is p(t) = origin + t * direction; direction need not be unit and
// t is measured in units of |direction|. The image caster uses the optical-frame
// direction (x', y', 1), so its t is the optical-frame depth z.
//
// Texture coordinates: u to the right, v down the texture image, both in [0, 1], as a
// viewer outside the surface sees it (textures are never mirrored):
//  - Box: each face spans the face; side faces have v = 0 at the top (+z) edge; the
//    top/bottom faces map x to v and y to u.
//  - Cylinder: u around the axis (counter-clockwise seen from b), v = 0 at b, 1 at a.
//    Caps/capsule spheres: planar map of the cap disc.
//  - Ellipsoid: u = longitude, v = colatitude (for material.texture); the face photo
//    is handled by sample_surface (see there).
//
// Thread safety: everything is re-entrant; an ImageCaster is used by one thread.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "drivers/sim/scene.hpp"
#include "hal/types.hpp"

namespace att::sim {

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
};

enum class PrimitiveKind : std::uint8_t { kNone, kFloor, kBox, kCylinder, kEllipsoid };

/// Box faces (part of a Hit on a box).
enum BoxFace : int { kFacePosX = 0, kFaceNegX = 1, kFacePosY = 2, kFaceNegY = 3, kFacePosZ = 4, kFaceNegZ = 5 };
/// Cylinder parts: side, cap (or capsule sphere) at a, at b.
enum CylinderPart : int { kCylSide = 0, kCylEndA = 1, kCylEndB = 2 };

struct Hit {
  double t = std::numeric_limits<double>::infinity();  ///< ray parameter of the hit
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< world frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< world frame, unit, outward
  double u = 0, v = 0;                                ///< texture coordinates in [0, 1]
  PrimitiveKind kind = PrimitiveKind::kNone;
  int index = -1;  ///< into scene.boxes / cylinders / ellipsoids (-1 for the floor)
  int part = 0;    ///< BoxFace or CylinderPart; 0 otherwise
  const Material* material = nullptr;
  const Ellipsoid* ellipsoid = nullptr;            ///< set for ellipsoid hits (face mapping)
  Eigen::Vector3d local = Eigen::Vector3d::Zero();  ///< ellipsoid hits: point in the ellipsoid frame
  double u_span_m = 1.0;  ///< surface length (metres) that u = 0..1 spans here (texture filtering)
};

/// Nearest intersection with t in [t_min, t_max]. On a hit fills `hit` (t, point, normal,
/// u, v, kind, part, material; index is left at -1 for the single-primitive calls) and
/// returns true. A ray starting inside a primitive hits its inside surface (normal still
/// outward).
bool intersect(const Box& box, const Ray& ray, double t_min, double t_max, Hit& hit);
bool intersect(const Cylinder& cyl, const Ray& ray, double t_min, double t_max, Hit& hit);
bool intersect(const Ellipsoid& ell, const Ray& ray, double t_min, double t_max, Hit& hit);
/// The infinite floor plane z = 0 (seen from above only). u, v = world x, y in metres.
bool intersect_floor(const Material& floor, const Ray& ray, double t_min, double t_max, Hit& hit);
/// Nearest hit over the whole scene, brute force (reference for tests and tools).
bool intersect(const Scene& scene, const Ray& ray, double t_min, double t_max, Hit& hit);

/// Appearance of a surface point.
struct SurfaceSample {
  float b = 0, g = 0, r = 0;  ///< unshaded colour, 0..255
  /// Multiplier of the material's near-infrared reflectivity from the texture brightness
  /// (ToF amplitude): 1 where the surface has no texture; 0.15 + 0.85 * luma/255 on a
  /// texture, the face photo, skin and hair.
  float nir = 1.f;
};

/// Bilinear texture lookup (u, v in [0, 1], clamped). Returns false if tex is empty.
bool sample_texture(const Texture& tex, double u, double v, float& b, float& g, float& r);
/// Mip-mapped lookup: texels_per_pixel > 1 selects a 2x2-box-filtered level (floor of
/// log2) so that minified photos do not alias. Levels are built on first use and cached
/// per thread (keyed by the texture's address, size and a sample of its bytes, which is
/// re-checked once per frame, see texture_cache_new_frame()).
bool sample_texture_filtered(const Texture& tex, double u, double v, double texels_per_pixel, float& b, float& g,
                             float& r);

/// Colour and NIR factor at a hit. Ellipsoids with a face_texture: the photo is projected
/// orthographically along the ellipsoid's +x axis over face_width_m (ellipsoid y, u grows
/// towards +y, which is the viewer's right when facing the head) x face_height_m
/// (ellipsoid z, v = 0 at the top), centred on the x axis, on the front half (x > 0);
/// the rest of the front below the face's top edge is `skin`, the back half and the top
/// above the face are hair (material.colour).
/// footprint_m: width of the pixel's footprint on the surface (metres, e.g. depth / fx);
/// 0 = no filtering (plain bilinear).
SurfaceSample sample_surface(const Hit& hit, double footprint_m = 0.0);
/// The face-photo part of sample_surface: s holds the material (hair) colour on entry;
/// local = the hit point in the ellipsoid frame (Hit::local). Sets colour and nir.
void sample_face(const Ellipsoid& e, const Eigen::Vector3d& local, double footprint_m, SurfaceSample& s);
/// Starts a new frame for the mip cache: each cached texture's byte sample is compared
/// again on its next use (a texture freed and another allocated at the same address is
/// detected). ImageCaster::prepare() calls it.
void texture_cache_new_frame();

/// The camera ray model of both image renderers (ToF and colour), in one place: pinhole
/// K, no distortion, pixel centres at integer coordinates. The ray through image point
/// (x, y) has the optical-frame direction (x', y', 1), x' = (x - cx) / fx,
/// y' = (y - cy) / fy, so its parameter is the optical depth z and its range is
/// z * |(x', y', 1)|. The same direction as an affine map of the pixel coordinates
/// (what ImageCaster expresses in every primitive's frame, once per frame):
/// (x', y', 1) = base + x ex + y ey, ex = (1/fx, 0, 0), ey = (0, 1/fy, 0),
/// base = (-cx/fx, -cy/fy, 1).
struct PixelRays {
  hal::Intrinsics K;
  double inv_fx = 1.0, inv_fy = 1.0;

  PixelRays() = default;
  explicit PixelRays(const hal::Intrinsics& k) : K(k), inv_fx(1.0 / k.fx), inv_fy(1.0 / k.fy) {}
  /// Optical-frame direction (x', y', 1) of the ray through (x, y).
  Eigen::Vector3d direction(double x, double y) const { return {(x - K.cx) / K.fx, (y - K.cy) / K.fy, 1.0}; }
  /// |direction(x, y)|: range = depth * length.
  double length(double x, double y) const {
    const double xp = (x - K.cx) / K.fx, yp = (y - K.cy) / K.fy;
    return std::sqrt(xp * xp + yp * yp + 1.0);
  }
  /// length() in float (sub-pixel rays of the ToF's edge pixels).
  float length_f(float x, float y) const {
    const float xp = (x - static_cast<float>(K.cx)) / static_cast<float>(K.fx);
    const float yp = (y - static_cast<float>(K.cy)) / static_cast<float>(K.fy);
    return std::sqrt(xp * xp + yp * yp + 1.f);
  }
  /// The affine map expressed in another frame: A maps optical-frame vectors there;
  /// A * direction(x, y) = base + x ex + y ey.
  void affine_map(const Eigen::Matrix3d& A, Eigen::Vector3d& base, Eigen::Vector3d& ex, Eigen::Vector3d& ey) const {
    ex = A.col(0) * inv_fx;
    ey = A.col(1) * inv_fy;
    base = A.col(2) - A.col(0) * (K.cx * inv_fx) - A.col(1) * (K.cy * inv_fy);
  }
};

/// Intrinsics of the renderers' ideal camera from its image size and fields of view
/// (hal::intrinsics_from_fov; vfov_deg <= 0: square pixels; sizes below 1 count as 1).
hal::Intrinsics camera_intrinsics(int width, int height, double hfov_deg, double vfov_deg = 0.0);

/// The renderers' accelerated caster for one camera and one scene (see file comment).
/// prepare() once per frame, then query. Keeps its buffers between frames (reuse one
/// ImageCaster per thread to avoid allocations).
class ImageCaster {
 public:
  /// Tile size, pixels: bands of 16 rows as wide as the image (up to 1024 px), because
  /// the per-row spans of a primitive are computed once per tile it overlaps and reject
  /// its misses cheaply (measured: 64-px tiles cost 3.7 % more instructions per lockstep
  /// run, 128 and 256 px in between; the output does not depend on the tile size).
  static constexpr int kTileW = 1024, kTileH = 16;
  static constexpr std::uint32_t kNoHit = 0xFFFFFFFFu;
  static constexpr std::uint32_t kFloorSlot = 0xFFFFFFFEu;
  static constexpr float kNearM = 0.02f;  ///< nearest depth seen (optical z, metres)

  /// world_T_optical: optical frame -> world. K: pinhole model of the image (pixel
  /// centres at integer coordinates; distortion ignored).
  void prepare(const Scene& scene, const Eigen::Isometry3d& world_T_optical, const hal::Intrinsics& K);

  /// Nearest hit through every pixel centre: depth (optical z, metres, +inf = none) and
  /// slot (primitive slot, kFloorSlot or kNoHit), row-major width x height. Resizes the
  /// vectors if needed.
  void cast_image(std::vector<float>& depth, std::vector<std::uint32_t>& slot) const;

  /// Nearest hit through image point (x, y) in pixels (must lie within half a pixel of
  /// the image). Returns the slot (kNoHit if none) and sets depth.
  std::uint32_t cast(float x, float y, float& depth) const;
  /// Hit of the ray through (x, y) with the primitive of `slot` only (kNoHit if none).
  std::uint32_t cast_slot(std::uint32_t slot, float x, float y, float& depth) const;

  /// Full hit (world point, normal, u, v, material) of slot at image point (x, y) and depth.
  /// face_uv = false leaves u, v at 0 on ellipsoids with a face photo (the renderers:
  /// sample_surface maps the photo from Hit::local, so longitude/colatitude are unused).
  /// with_point = false leaves Hit::point at zero (the renderers: sample_surface never
  /// reads it); every other member is the same.
  Hit hit(std::uint32_t slot, float x, float y, float depth, bool face_uv = true, bool with_point = true) const;

  /// sample_surface(hit(slot, x, y, depth, false, false), footprint_m) and, if normal is
  /// not null, that hit's normal, bit for bit; textured box faces and face-photo heads
  /// without building the full Hit (the renderers' textured pixels). slot: a primitive slot.
  SurfaceSample surface(std::uint32_t slot, float x, float y, float depth, double footprint_m,
                        Eigen::Vector3d* normal = nullptr) const;

  /// World-frame direction of the ray through (x, y), scaled so that its optical z is 1.
  Eigen::Vector3f direction_world(float x, float y) const;
  /// Unit world normal of slot at (x, y, depth) (cheaper than hit()).
  Eigen::Vector3f normal_world(std::uint32_t slot, float x, float y, float depth) const;
  /// -n . d / |d| at the hit of slot at (x, y, depth), d = the ray direction: the cosine
  /// of the incidence angle (negative for back faces). Inline: the ToF's hot path.
  float cos_incidence(std::uint32_t slot, float x, float y, float depth) const {
    if (slot == kNoHit) return 0.f;
    if (slot == kFloorSlot) {
      const Eigen::Vector3f d = direction_world(x, y);
      return -d.z() / d.norm();
    }
    const Prim& p = prims_[slot >> 3];
    const int part = static_cast<int>(slot & 7u);
    const Eigen::Vector3f dl = p.base + x * p.ex + y * p.ey;  // local direction
    Eigen::Vector3f g;     // outward normal direction, local frame
    Eigen::Vector3f dm = dl;  // direction in a metric (orthonormal) local frame
    switch (p.kind) {
      case PrimitiveKind::kBox: {
        g = Eigen::Vector3f::Zero();
        g[part >> 1] = (part & 1) ? -1.f : 1.f;
        break;
      }
      case PrimitiveKind::kCylinder: {
        const Eigen::Vector3f q = p.o + depth * dl;
        if (part == kCylSide)
          g = Eigen::Vector3f(q.x(), q.y(), 0.f);
        else if (p.capsule)
          g = Eigen::Vector3f(q.x(), q.y(), q.z() - (part == kCylEndA ? -p.half.z() : p.half.z()));
        else
          g = Eigen::Vector3f(0.f, 0.f, part == kCylEndA ? -1.f : 1.f);
        break;
      }
      case PrimitiveKind::kEllipsoid: {
        // unit-sphere frame q; ellipsoid-frame gradient q / r; metric direction r * dl
        const Eigen::Vector3f q = p.o + depth * dl;
        g = q.cwiseProduct(p.inv_radii);
        dm = dl.cwiseQuotient(p.inv_radii);
        break;
      }
      default: return 0.f;
    }
    const float den = g.norm() * dm.norm();
    return den > 0.f ? -g.dot(dm) / den : 0.f;
  }
  /// True if slot's surface has a texture or a face texture (needs sample_surface).
  bool textured(std::uint32_t slot) const { return slot < kFloorSlot && prims_[slot >> 3].textured; }
  /// Kind of a slot's primitive (kFloor, kNone for kNoHit).
  PrimitiveKind kind_of(std::uint32_t slot) const {
    if (slot == kNoHit) return PrimitiveKind::kNone;
    if (slot == kFloorSlot) return PrimitiveKind::kFloor;
    return prims_[slot >> 3].kind;
  }
  /// Material of a slot (floor included); nullptr for kNoHit.
  const Material* material(std::uint32_t slot) const {
    if (slot == kNoHit) return nullptr;
    if (slot == kFloorSlot) return &scene_->floor_material;
    return prims_[slot >> 3].material;
  }
  /// Primitive (without part) of a slot, for "same primitive" tests. kNoHit -> kNoHit.
  static std::uint32_t primitive_of(std::uint32_t slot) {
    return slot >= kFloorSlot ? slot : slot >> 3;
  }

  /// simd = false: the image pass tests every primitive with the scalar per-pixel loop
  /// (tests compare it with the default SSE2 paths, which must give the same bits).
  void set_simd(bool simd) { simd_ = simd; }

  /// The camera ray model of the prepared frame.
  const PixelRays& rays() const { return rays_; }
  int width() const { return K_.width; }
  int height() const { return K_.height; }
  std::size_t primitive_count() const { return prims_.size(); }
  /// Mean number of candidate primitives per tile (diagnostics, benchmark).
  double mean_candidates_per_tile() const;

  /// Prepared primitive (float, canonical local frame). Public for the implementation's
  /// helpers only.
  struct Prim {
    PrimitiveKind kind = PrimitiveKind::kNone;
    bool capsule = false;
    bool textured = false;  ///< material texture or face texture
    int index = -1;
    Eigen::Vector3f half = Eigen::Vector3f::Zero();  ///< box: half extents; cylinder: (r, r, half length)
    float radius = 0;
    Eigen::Vector3f o = Eigen::Vector3f::Zero();      ///< camera centre, local frame
    Eigen::Vector3f base, ex, ey;                     ///< local direction = base + x * ex + y * ey
    Eigen::Matrix3d local_to_world = Eigen::Matrix3d::Identity();  ///< linear part (incl. ellipsoid radii)
    Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();        ///< local origin in the world
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();        ///< local axes -> world (pure rotation)
    Eigen::Matrix3f rotation_f = Eigen::Matrix3f::Identity();
    Eigen::Vector3f inv_radii = Eigen::Vector3f::Ones();           ///< ellipsoid: 1 / radii
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  ///< projected bounding rect (inclusive pixels)
    int n_faces = -1;  ///< box seen from outside: number of faces facing the camera (-1: inside)
    int faces[3] = {0, 0, 0};
    const Material* material = nullptr;
    const Ellipsoid* ellipsoid = nullptr;
  };

  /// Prepared primitive of a (non-floor, hit) slot.
  const Prim& prim(std::uint32_t slot) const { return prims_[slot >> 3]; }

 private:
  float floor_depth(float x, float y) const;
  void fill_floor(float* depth, std::uint32_t* slot) const;  ///< floor depth/slot of every pixel
  std::uint32_t cast_prim(const Prim& p, std::uint32_t idx, float x, float y, float t_max, float& t) const;

  hal::Intrinsics K_;
  PixelRays rays_;
  const Scene* scene_ = nullptr;
  Eigen::Isometry3d world_T_optical_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3f R_wo_ = Eigen::Matrix3f::Identity();  ///< optical -> world rotation
  Eigen::Vector3f cam_w_ = Eigen::Vector3f::Zero();
  float floor_base_ = 0, floor_ex_ = 0, floor_ey_ = 0;  ///< world dz = base + x ex + y ey
  bool floor_ = false;
  bool simd_ = true;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<Prim> prims_;
  std::vector<std::uint32_t> tile_start_;   ///< CSR offsets, tiles_x * tiles_y + 1
  std::vector<std::uint32_t> tile_prims_;   ///< candidate primitive indices
  std::vector<std::uint32_t> fill_;         ///< scratch for building tile_prims_
};

}  // namespace att::sim
