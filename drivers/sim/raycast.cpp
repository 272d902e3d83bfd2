#include "drivers/sim/raycast.hpp"

#include "hal/geometry.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace att::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

// ------------------------------------------------------------------------------------
// Intersections in the canonical local frames. o = ray origin, d = direction (any
// length); on a hit t (in units of |d|) and part are written and true is returned.
// Shared by the double reference API and the float image caster.

// Box [-h, h]^3 (slab method). From inside: the exit face.
template <class T>
inline bool hit_box(const V3<T>& o, const V3<T>& d, const V3<T>& h, T t_min, T t_max, T& t, int& part) {
  T t0 = -std::numeric_limits<T>::infinity();
  T t1 = std::numeric_limits<T>::infinity();
  int f0 = -1, f1 = -1;
  for (int i = 0; i < 3; ++i) {
    const T inv = T(1) / d[i];
    T ta = (-h[i] - o[i]) * inv;
    T tb = (h[i] - o[i]) * inv;
    int fa = 2 * i + 1, fb = 2 * i;  // entering through -face when d > 0
    if (!(ta <= tb)) {  // also catches NaN (origin exactly on a slab plane, d = 0)
      if (ta != ta || tb != tb) {
        if (o[i] < -h[i] || o[i] > h[i]) return false;
        continue;
      }
      std::swap(ta, tb);
      std::swap(fa, fb);
    }
    if (ta > t0) {
      t0 = ta;
      f0 = fa;
    }
    if (tb < t1) {
      t1 = tb;
      f1 = fb;
    }
  }
  if (t0 > t1) return false;
  if (t0 >= t_min && f0 >= 0) {
    if (t0 > t_max) return false;
    t = t0;
    part = f0;
    return true;
  }
  if (t1 >= t_min && t1 <= t_max && f1 >= 0) {
    t = t1;
    part = f1;
    return true;
  }
  return false;
}

// Box seen from outside: only the (at most 3) faces facing the origin can be the entry
// face. Division-free rejection: for face axis i at x_i = s h_i, the hit lies on the
// face iff |o_j d_i + (s h_i - o_i) d_j| <= h_j |d_i| for both other axes j.
template <class T>
inline bool hit_box_outside(const V3<T>& o, const V3<T>& d, const V3<T>& h, const int* faces, int n_faces, T t_min,
                            T t_max, T& t, int& part) {
  for (int k = 0; k < n_faces; ++k) {
    const int f = faces[k];
    const int i = f >> 1;
    const T s = (f & 1) ? T(-1) : T(1);
    const T di = d[i];
    if (s * di >= T(0)) continue;
    const T num = s * h[i] - o[i];
    const int j = i == 0 ? 1 : 0, l = i == 2 ? 1 : 2;
    const T adi = std::abs(di);
    if (std::abs(o[j] * di + num * d[j]) > h[j] * adi) continue;
    if (std::abs(o[l] * di + num * d[l]) > h[l] * adi) continue;
    const T tt = num / di;
    if (tt < t_min || tt > t_max) return false;
    t = tt;
    part = f;
    return true;
  }
  return false;
}

// Sphere of radius rad centred at c (c given as its z offset along the local z axis).
template <class T>
inline bool hit_sphere(const V3<T>& o, const V3<T>& d, T cz, T rad, T t_min, T t_max, T& t) {
  const V3<T> oc(o.x(), o.y(), o.z() - cz);
  const T a = d.squaredNorm();
  const T b = oc.dot(d);
  const T c = oc.squaredNorm() - rad * rad;
  const T disc = b * b - a * c;
  if (disc < T(0)) return false;
  const T s = std::sqrt(disc);
  T tt = (-b - s) / a;
  if (tt < t_min) tt = (-b + s) / a;
  if (tt < t_min || tt > t_max) return false;
  t = tt;
  return true;
}

// Cylinder along local z, radius r, z in [-hl, hl]; flat caps or capsule spheres.
template <class T>
__attribute__((always_inline)) inline bool hit_cylinder(const V3<T>& o, const V3<T>& d, T r, T hl, bool capsule, T t_min, T t_max, T& t,
                         int& part) {
  bool any = false;
  T best = t_max;
  const T a = d.x() * d.x() + d.y() * d.y();
  if (a > T(0)) {
    const T b = o.x() * d.x() + o.y() * d.y();
    const T c = o.x() * o.x() + o.y() * o.y() - r * r;
    const T disc = b * b - a * c;
    // Missing the infinite cylinder means missing the caps and capsule spheres too.
    if (disc < T(0)) return false;
    {
      const T s = std::sqrt(disc);
      for (int k = 0; k < 2; ++k) {
        const T tc = k == 0 ? (-b - s) / a : (-b + s) / a;  // the exit only if needed
        if (tc >= t_min && tc <= best) {
          const T z = o.z() + tc * d.z();
          if (z >= -hl && z <= hl) {
            best = tc;
            part = kCylSide;
            any = true;
            // Origin outside the infinite cylinder and the ray enters it within the
            // side: that is where it enters the (convex) capsule, so the end spheres
            // cannot be nearer.
            if (capsule && k == 0 && c > T(0)) {
              t = best;
              return true;
            }
            break;
          }
        }
      }
    }
  }
  if (capsule) {
    T ts;
    if (hit_sphere<T>(o, d, -hl, r, t_min, best, ts)) {
      // only the half of the sphere outside the cylinder part counts (else the side hit wins)
      if (o.z() + ts * d.z() <= -hl) {
        best = ts;
        part = kCylEndA;
        any = true;
      }
    }
    if (hit_sphere<T>(o, d, hl, r, t_min, best, ts)) {
      if (o.z() + ts * d.z() >= hl) {
        best = ts;
        part = kCylEndB;
        any = true;
      }
    }
  } else if (d.z() != T(0)) {
    const T caps[2] = {-hl, hl};
    for (int k = 0; k < 2; ++k) {
      const T tc = (caps[k] - o.z()) / d.z();
      if (tc >= t_min && tc <= best) {
        const T x = o.x() + tc * d.x(), y = o.y() + tc * d.y();
        if (x * x + y * y <= r * r) {
          best = tc;
          part = k == 0 ? kCylEndA : kCylEndB;
          any = true;
        }
      }
    }
  }
  if (any) t = best;
  return any;
}

// ------------------------------------------------------------------------------------
// Double-precision frames of the primitives.

struct Frame {
  PrimitiveKind kind = PrimitiveKind::kNone;
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();  // local -> world linear part
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // local axes -> world rotation
  Eigen::Vector3d c = Eigen::Vector3d::Zero();      // local origin in the world
  Eigen::Vector3d half = Eigen::Vector3d::Zero();   // box half extents; cyl (r, r, hl); ellipsoid radii
  double radius = 0;
  bool capsule = false;
  const Material* material = nullptr;
  const Ellipsoid* ellipsoid = nullptr;

  Frame() = default;
  Frame(PrimitiveKind k, const Eigen::Matrix3d& M_, const Eigen::Matrix3d& R_, const Eigen::Vector3d& c_,
        const Eigen::Vector3d& half_, double radius_, bool capsule_, const Material* material_,
        const Ellipsoid* ellipsoid_)
      : kind(k), M(M_), R(R_), c(c_), half(half_), radius(radius_), capsule(capsule_), material(material_),
        ellipsoid(ellipsoid_) {}
};

// An orthonormal basis with z along the (unit) axis and x towards `front` (projected
// orthogonal to z; world y instead if front is nearly along the axis), so a cylinder's
// texture centre (u = 0.5) faces `front` and its seam the other way.
Eigen::Matrix3d basis_along(const Eigen::Vector3d& z, const Eigen::Vector3d& front = Eigen::Vector3d::UnitX()) {
  const Eigen::Vector3d f = front.norm() > 1e-12 ? Eigen::Vector3d(front.normalized()) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d ref = std::abs(f.dot(z)) > 0.9 ? Eigen::Vector3d::UnitY() : f;
  const Eigen::Vector3d x = (ref - ref.dot(z) * z).normalized();  // upright axis, front +x: x = world x
  Eigen::Matrix3d B;
  B.col(0) = x;
  B.col(1) = z.cross(x);
  B.col(2) = z;
  return B;
}

Frame frame_of(const Box& b) {
  Frame f;
  f.kind = PrimitiveKind::kBox;
  f.R = b.pose.rotation();
  f.M = f.R;
  f.c = b.pose.translation();
  f.half = b.half_extents_m;
  f.material = &b.material;
  return f;
}

Frame frame_of(const Cylinder& cy) {
  Frame f;
  f.kind = PrimitiveKind::kCylinder;
  Eigen::Vector3d axis = cy.b_m - cy.a_m;
  const double len = axis.norm();
  axis = len > 1e-12 ? Eigen::Vector3d(axis / len) : Eigen::Vector3d::UnitZ();
  f.R = basis_along(axis, cy.texture_front);
  f.M = f.R;
  f.c = 0.5 * (cy.a_m + cy.b_m);
  f.radius = cy.radius_m;
  f.half = Eigen::Vector3d(cy.radius_m, cy.radius_m, 0.5 * len);
  f.capsule = cy.capped_spheres;
  f.material = &cy.material;
  return f;
}

Frame frame_of(const Ellipsoid& e) {
  Frame f;
  f.kind = PrimitiveKind::kEllipsoid;
  f.R = e.pose.rotation();
  f.half = e.radii_m;
  f.M = f.R * e.radii_m.asDiagonal();
  f.c = e.pose.translation();
  f.material = &e.material;
  f.ellipsoid = &e;
  return f;
}

// Bounding box of the primitive in its canonical local frame: [-ext, ext].
Eigen::Vector3d local_extent(const Frame& f) {
  switch (f.kind) {
    case PrimitiveKind::kBox: return f.half;
    case PrimitiveKind::kCylinder:
      return {f.radius, f.radius, f.half.z() + (f.capsule ? f.radius : 0.0)};
    case PrimitiveKind::kEllipsoid: return Eigen::Vector3d::Ones();
    default: return Eigen::Vector3d::Zero();
  }
}

template <class T>
bool hit_local(const Frame& f, const V3<T>& o, const V3<T>& d, T t_min, T t_max, T& t, int& part) {
  switch (f.kind) {
    case PrimitiveKind::kBox: return hit_box<T>(o, d, f.half.cast<T>(), t_min, t_max, t, part);
    case PrimitiveKind::kCylinder:
      return hit_cylinder<T>(o, d, T(f.radius), T(f.half.z()), f.capsule, t_min, t_max, t, part);
    case PrimitiveKind::kEllipsoid:
      part = 0;
      return hit_sphere<T>(o, d, T(0), T(1), t_min, t_max, t);
    default: return false;
  }
}

// Fill the geometric part of a Hit from the local point p (canonical frame).
// face_uv = false: for an ellipsoid with a face photo, u and v (longitude, colatitude)
// are left at 0 (sample_surface maps the photo from hit.local and never reads them).
// with_point = false leaves hit.point at zero (the renderers never read it).
// F: Frame, or PrimFrame (an ImageCaster primitive's members by reference, no copies).
struct PrimFrame {
  PrimitiveKind kind;
  const Eigen::Matrix3d& M;
  const Eigen::Matrix3d& R;
  const Eigen::Vector3d& c;
  Eigen::Vector3d half;
  double radius;
  bool capsule;
  const Material* material;
  const Ellipsoid* ellipsoid;
};
template <class F>
void finish(const F& f, const Eigen::Vector3d& p, int part, double t, Hit& hit, bool face_uv = true,
            bool with_point = true) {
  hit.t = t;
  hit.kind = f.kind;
  hit.part = part;
  hit.material = f.material;
  hit.ellipsoid = f.ellipsoid;
  if (with_point) hit.point = f.M * p + f.c;
  Eigen::Vector3d n_local = Eigen::Vector3d::UnitZ();
  switch (f.kind) {
    case PrimitiveKind::kBox: {
      const int axis = part / 2;
      const double sgn = (part % 2 == 0) ? 1.0 : -1.0;
      n_local = Eigen::Vector3d::Zero();
      n_local[axis] = sgn;
      const Eigen::Vector3d q = p.cwiseQuotient(f.half.cwiseMax(1e-12));  // -1..1 over the box
      const double qx = q.x(), qy = q.y(), qz = q.z();
      switch (part) {
        case kFacePosX: hit.u = 0.5 + 0.5 * qy; hit.v = 0.5 - 0.5 * qz; break;
        case kFaceNegX: hit.u = 0.5 - 0.5 * qy; hit.v = 0.5 - 0.5 * qz; break;
        case kFacePosY: hit.u = 0.5 - 0.5 * qx; hit.v = 0.5 - 0.5 * qz; break;
        case kFaceNegY: hit.u = 0.5 + 0.5 * qx; hit.v = 0.5 - 0.5 * qz; break;
        case kFacePosZ: hit.u = 0.5 + 0.5 * qy; hit.v = 0.5 + 0.5 * qx; break;
        default: hit.u = 0.5 + 0.5 * qy; hit.v = 0.5 - 0.5 * qx; break;
      }
      hit.u_span_m = 2.0 * ((part == kFacePosX || part == kFaceNegX || part >= kFacePosZ) ? f.half.y() : f.half.x());
      hit.normal = f.R * n_local;
      break;
    }
    case PrimitiveKind::kCylinder: {
      const double hl = f.half.z();
      if (part == kCylSide) {
        n_local = Eigen::Vector3d(p.x(), p.y(), 0.0);
        hit.u = std::atan2(p.y(), p.x()) / (2 * kPi) + 0.5;
        hit.v = hl > 0 ? 0.5 - 0.5 * p.z() / hl : 0.5;
        hit.u_span_m = 2 * kPi * f.radius;
      } else {
        hit.u_span_m = 2 * f.radius;
        const double cz = part == kCylEndA ? -hl : hl;
        n_local = f.capsule ? Eigen::Vector3d(p.x(), p.y(), p.z() - cz) : Eigen::Vector3d(0, 0, cz < 0 ? -1 : 1);
        if (!f.capsule && hl == 0) n_local = Eigen::Vector3d(0, 0, part == kCylEndA ? -1 : 1);
        hit.u = 0.5 + 0.5 * p.x() / std::max(f.radius, 1e-12);
        hit.v = 0.5 - 0.5 * p.y() / std::max(f.radius, 1e-12);
      }
      const double nn = n_local.norm();
      hit.normal = f.R * (nn > 0 ? Eigen::Vector3d(n_local / nn) : Eigen::Vector3d::UnitZ());
      break;
    }
    case PrimitiveKind::kEllipsoid: {
      hit.local = p.cwiseProduct(f.half);
      hit.u_span_m = 2 * kPi * std::max(f.half.x(), f.half.y());
      if (face_uv || f.ellipsoid == nullptr || f.ellipsoid->face_texture == nullptr) {
        hit.u = std::atan2(p.y(), p.x()) / (2 * kPi) + 0.5;
        hit.v = std::acos(std::clamp(p.z() / std::max(p.norm(), 1e-12), -1.0, 1.0)) / kPi;
      }
      const Eigen::Vector3d g = p.cwiseQuotient(f.half);
      hit.normal = (f.R * g).normalized();
      break;
    }
    default: break;
  }
  hit.u = std::clamp(hit.u, 0.0, 1.0);
  hit.v = std::clamp(hit.v, 0.0, 1.0);
}

bool intersect_frame(const Frame& f, const Ray& ray, double t_min, double t_max, Hit& hit) {
  const Eigen::Matrix3d Minv = f.M.inverse();
  const Eigen::Vector3d o = Minv * (ray.origin - f.c);
  const Eigen::Vector3d d = Minv * ray.direction;
  double t = 0;
  int part = 0;
  if (!hit_local<double>(f, o, d, t_min, t_max, t, part)) return false;
  finish(f, o + t * d, part, t, hit);
  hit.index = -1;
  return true;
}

inline float luma(float b, float g, float r) { return 0.114f * b + 0.587f * g + 0.299f * r; }
inline float nir_of(float b, float g, float r) { return 0.15f + 0.85f * luma(b, g, r) / 255.f; }

}  // namespace

// ------------------------------------------------------------------ reference API ----

bool intersect(const Box& box, const Ray& ray, double t_min, double t_max, Hit& hit) {
  return intersect_frame(frame_of(box), ray, t_min, t_max, hit);
}
bool intersect(const Cylinder& cyl, const Ray& ray, double t_min, double t_max, Hit& hit) {
  return intersect_frame(frame_of(cyl), ray, t_min, t_max, hit);
}
bool intersect(const Ellipsoid& ell, const Ray& ray, double t_min, double t_max, Hit& hit) {
  return intersect_frame(frame_of(ell), ray, t_min, t_max, hit);
}

bool intersect_floor(const Material& floor, const Ray& ray, double t_min, double t_max, Hit& hit) {
  if (!(ray.origin.z() > 0.0) || !(ray.direction.z() < 0.0)) return false;
  const double t = -ray.origin.z() / ray.direction.z();
  if (t < t_min || t > t_max) return false;
  hit.t = t;
  hit.point = ray.origin + t * ray.direction;
  hit.point.z() = 0.0;
  hit.normal = Eigen::Vector3d::UnitZ();
  hit.u = hit.point.x();
  hit.v = hit.point.y();
  hit.kind = PrimitiveKind::kFloor;
  hit.index = -1;
  hit.part = 0;
  hit.material = &floor;
  hit.ellipsoid = nullptr;
  return true;
}

bool intersect(const Scene& scene, const Ray& ray, double t_min, double t_max, Hit& hit) {
  bool any = false;
  Hit h;
  if (scene.has_floor && intersect_floor(scene.floor_material, ray, t_min, t_max, h)) {
    hit = h;
    t_max = h.t;
    any = true;
  }
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    if (intersect(scene.boxes[i], ray, t_min, t_max, h)) {
      hit = h;
      hit.index = static_cast<int>(i);
      t_max = h.t;
      any = true;
    }
  }
  for (std::size_t i = 0; i < scene.cylinders.size(); ++i) {
    if (intersect(scene.cylinders[i], ray, t_min, t_max, h)) {
      hit = h;
      hit.index = static_cast<int>(i);
      t_max = h.t;
      any = true;
    }
  }
  for (std::size_t i = 0; i < scene.ellipsoids.size(); ++i) {
    if (intersect(scene.ellipsoids[i], ray, t_min, t_max, h)) {
      hit = h;
      hit.index = static_cast<int>(i);
      t_max = h.t;
      any = true;
    }
  }
  return any;
}

bool sample_texture(const Texture& tex, double u, double v, float& b, float& g, float& r) {
  if (tex.width <= 0 || tex.height <= 0 ||
      tex.bgr.size() < static_cast<std::size_t>(tex.width) * static_cast<std::size_t>(tex.height) * 3)
    return false;
  const double x = std::clamp(u, 0.0, 1.0) * tex.width - 0.5;
  const double y = std::clamp(v, 0.0, 1.0) * tex.height - 0.5;
  // x, y >= -0.5, so floor() is -1 below 0 and truncation above (no libm call)
  const int x0 = std::clamp(x < 0.0 ? -1 : static_cast<int>(x), 0, tex.width - 1);
  const int y0 = std::clamp(y < 0.0 ? -1 : static_cast<int>(y), 0, tex.height - 1);
  const int x1 = std::min(x0 + 1, tex.width - 1);
  const int y1 = std::min(y0 + 1, tex.height - 1);
  const float fx = static_cast<float>(std::clamp(x - x0, 0.0, 1.0));
  const float fy = static_cast<float>(std::clamp(y - y0, 0.0, 1.0));
  const std::uint8_t* p00 = &tex.bgr[(static_cast<std::size_t>(y0) * tex.width + x0) * 3];
  const std::uint8_t* p01 = &tex.bgr[(static_cast<std::size_t>(y0) * tex.width + x1) * 3];
  const std::uint8_t* p10 = &tex.bgr[(static_cast<std::size_t>(y1) * tex.width + x0) * 3];
  const std::uint8_t* p11 = &tex.bgr[(static_cast<std::size_t>(y1) * tex.width + x1) * 3];
  float out[4];
#if defined(__SSE2__)
  // The three channels in SSE2 lanes 0-2 with exactly the scalar operations below
  // (int difference, exact int -> float, then float mul/add/sub): the same bits.
  {
    const __m128i zero = _mm_setzero_si128();
    auto texel = [zero](const std::uint8_t* q) {  // 3 bytes -> 4 x int32 (lane 3 = 0), no over-read
      const int v = q[0] | (q[1] << 8) | (q[2] << 16);
      return _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(v), zero), zero);
    };
    // 4-byte loads where they stay inside the image (p11 is the highest texel): lane 3
    // then holds the next texel's first byte, which is never used.
    auto texel4 = [zero](const std::uint8_t* q) {
      int v;
      std::memcpy(&v, q, sizeof v);
      return _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(v), zero), zero);
    };
    const bool inside = p11 + 4 <= tex.bgr.data() + tex.bgr.size();
    const __m128i a00 = inside ? texel4(p00) : texel(p00), a01 = inside ? texel4(p01) : texel(p01),
                  a10 = inside ? texel4(p10) : texel(p10), a11 = inside ? texel4(p11) : texel(p11);
    const __m128 vfx = _mm_set1_ps(fx), vfy = _mm_set1_ps(fy);
    const __m128 top =
        _mm_add_ps(_mm_cvtepi32_ps(a00), _mm_mul_ps(vfx, _mm_cvtepi32_ps(_mm_sub_epi32(a01, a00))));
    const __m128 bot =
        _mm_add_ps(_mm_cvtepi32_ps(a10), _mm_mul_ps(vfx, _mm_cvtepi32_ps(_mm_sub_epi32(a11, a10))));
    _mm_storeu_ps(out, _mm_add_ps(top, _mm_mul_ps(vfy, _mm_sub_ps(bot, top))));
  }
#else
  for (int c = 0; c < 3; ++c) {
    const float top = p00[c] + fx * (p01[c] - p00[c]);
    const float bot = p10[c] + fx * (p11[c] - p10[c]);
    out[c] = top + fy * (bot - top);
  }
#endif
  b = out[0];
  g = out[1];
  r = out[2];
  return true;
}

namespace {

struct MipEntry {
  const void* data = nullptr;
  int width = 0, height = 0;
  std::uint64_t signature = 0;
  std::uint64_t epoch = 0;
  std::vector<Texture> levels;  // level 1, 2, ... (level 0 is the texture itself)
};

std::uint64_t signature_of(const Texture& t) {
  std::uint64_t h = 1469598103934665603ull;
  const std::size_t n = t.bgr.size();
  const std::size_t step = std::max<std::size_t>(1, n / 257);
  for (std::size_t i = 0; i < n; i += step) h = (h ^ t.bgr[i]) * 1099511628211ull;
  return h;
}

struct MipCache {
  std::vector<MipEntry> entries;
  std::uint64_t epoch = 1;  // bumped per frame: signatures are re-checked once per frame
  std::size_t last = static_cast<std::size_t>(-1);  // index of the entry returned last
};
MipCache& mip_cache() {
  thread_local MipCache c;
  return c;
}

const MipEntry& mips_of(const Texture& t) {
  MipCache& mc = mip_cache();
  std::vector<MipEntry>& cache = mc.entries;
  // Consecutive pixels mostly sample one texture: try the entry found last first.
  if (mc.last < cache.size()) {
    const MipEntry& e = cache[mc.last];
    if (e.data == t.bgr.data() && e.width == t.width && e.height == t.height && e.epoch == mc.epoch) return e;
  }
  for (MipEntry& e : cache) {
    if (e.data != t.bgr.data() || e.width != t.width || e.height != t.height) continue;
    mc.last = static_cast<std::size_t>(&e - cache.data());
    if (e.epoch == mc.epoch) return e;
    if (e.signature == signature_of(t)) {
      e.epoch = mc.epoch;
      return e;
    }
    e.data = nullptr;  // stale: same address, other pixels
  }
  const std::uint64_t sig = signature_of(t);
  // Entries of textures no frame has sampled for a while (a person who left; a buffer
  // reused for other pixels) go, so the cache holds about the textures in view rather
  // than filling up to kMaxEntries with visitors long gone (a soak's slow memory growth).
  constexpr std::uint64_t kIdleFrames = 300;
  cache.erase(std::remove_if(cache.begin(), cache.end(),
                             [&](const MipEntry& x) { return x.data == nullptr || mc.epoch - x.epoch > kIdleFrames; }),
              cache.end());
  constexpr std::size_t kMaxEntries = 64;
  if (cache.size() >= kMaxEntries) cache.erase(cache.begin());
  MipEntry e;
  e.data = t.bgr.data();
  e.width = t.width;
  e.height = t.height;
  e.signature = sig;
  e.epoch = mc.epoch;
  const Texture* src = &t;
  while (src->width > 1 && src->height > 1) {
    Texture d;
    d.width = src->width / 2;
    d.height = src->height / 2;
    d.bgr.resize(static_cast<std::size_t>(d.width) * d.height * 3);
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x)
        for (int c = 0; c < 3; ++c) {
          auto at = [&](int xx, int yy) {
            return static_cast<int>(src->bgr[(static_cast<std::size_t>(yy) * src->width + xx) * 3 + c]);
          };
          const int sum = at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1);
          d.bgr[(static_cast<std::size_t>(y) * d.width + x) * 3 + c] = static_cast<std::uint8_t>((sum + 2) / 4);
        }
    e.levels.push_back(std::move(d));
    src = &e.levels.back();
  }
  cache.push_back(std::move(e));
  mc.last = cache.size() - 1;
  return cache.back();
}

}  // namespace

void texture_cache_new_frame() { ++mip_cache().epoch; }

bool sample_texture_filtered(const Texture& tex, double u, double v, double texels_per_pixel, float& b, float& g,
                             float& r) {
  if (!(texels_per_pixel >= 2.0)) return sample_texture(tex, u, v, b, g, r);
  const MipEntry& e = mips_of(tex);
  // floor(log2(tpp)) from the binary exponent (tpp >= 2): frexp gives tpp = m 2^k, m in [0.5, 1)
  // (read from the bits: tpp is finite, normal and >= 2 here, so k = biased exponent - 1022)
  int k = 0;
  if (texels_per_pixel < 1e300)
    k = static_cast<int>((std::bit_cast<std::uint64_t>(texels_per_pixel) >> 52) & 0x7FF) - 1022;
  else
    k = 1 << 20;
  const int level = std::min(static_cast<int>(e.levels.size()), k - 1);
  if (level <= 0) return sample_texture(tex, u, v, b, g, r);
  return sample_texture(e.levels[static_cast<std::size_t>(level - 1)], u, v, b, g, r);
}

SurfaceSample sample_surface(const Hit& hit, double footprint_m) {
  SurfaceSample s;
  if (hit.material == nullptr) return s;
  const Material& m = *hit.material;
  s.b = m.colour.b;
  s.g = m.colour.g;
  s.r = m.colour.r;
  if (hit.kind == PrimitiveKind::kEllipsoid && hit.ellipsoid != nullptr && hit.ellipsoid->face_texture != nullptr) {
    sample_face(*hit.ellipsoid, hit.local, footprint_m, s);
    return s;
  }
  if (m.texture != nullptr && hit.kind != PrimitiveKind::kFloor) {
    const double tpp = footprint_m * m.texture->width / std::max(hit.u_span_m, 1e-6);
    if (sample_texture_filtered(*m.texture, hit.u, hit.v, tpp, s.b, s.g, s.r)) s.nir = nir_of(s.b, s.g, s.r);
  }
  return s;
}

void sample_face(const Ellipsoid& e, const Eigen::Vector3d& q, double footprint_m, SurfaceSample& s) {
  {
    // q: ellipsoid frame, metres
    const double fu = 0.5 + q.y() / std::max(e.face_width_m, 1e-6);
    const double fv = 0.5 - q.z() / std::max(e.face_height_m, 1e-6);
    const bool front = q.x() > 0.0;
    const bool above = fv < 0.0;
    const double tpp = footprint_m * e.face_texture->width / std::max(e.face_width_m, 1e-6);
    if (front && fu >= 0.0 && fu <= 1.0 && fv >= 0.0 && fv <= 1.0 &&
        sample_texture_filtered(*e.face_texture, fu, fv, tpp, s.b, s.g, s.r)) {
      // photo
    } else if (front && !above) {
      s.b = e.skin.b;
      s.g = e.skin.g;
      s.r = e.skin.r;
    }  // else hair = material colour
    s.nir = nir_of(s.b, s.g, s.r);
  }
}

// ------------------------------------------------------------------- image caster ----

hal::Intrinsics camera_intrinsics(int width, int height, double hfov_deg, double vfov_deg) {
  return hal::intrinsics_from_fov(std::max(1, width), std::max(1, height), hfov_deg, vfov_deg);
}

void ImageCaster::prepare(const Scene& scene, const Eigen::Isometry3d& world_T_optical, const hal::Intrinsics& K) {
  texture_cache_new_frame();
  K_ = K;
  rays_ = PixelRays(K);
  scene_ = &scene;
  world_T_optical_ = world_T_optical;
  const Eigen::Matrix3d Rwo = world_T_optical.rotation();
  const Eigen::Vector3d cam = world_T_optical.translation();
  R_wo_ = Rwo.cast<float>();
  cam_w_ = cam.cast<float>();
  // Floor: world dz of the direction (x', y', 1) is linear in the pixel coordinates.
  floor_ = scene.has_floor && cam.z() > 0.0;
  {
    Eigen::Vector3d base, ex, ey;
    rays_.affine_map(Rwo, base, ex, ey);
    floor_ex_ = static_cast<float>(ex.z());
    floor_ey_ = static_cast<float>(ey.z());
    floor_base_ = static_cast<float>(base.z());
  }

  prims_.clear();
  const Eigen::Matrix3d Row = Rwo.transpose();
  auto add = [&](const Frame& f, int index) {
    // Project the local bounding box (clipped at the near plane) into the image.
    const Eigen::Vector3d ext = local_extent(f);
    const Eigen::Matrix3d A = Row * f.M;  // local -> optical
    const Eigen::Vector3d b = Row * (f.c - cam);
    Eigen::Vector3d corner[8];
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d s((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
      corner[k] = A * s.cwiseProduct(ext) + b;
    }
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    bool any = false;
    const double near = kNearM;
    auto take = [&](const Eigen::Vector3d& p) {
      const double x = K.fx * p.x() / p.z() + K.cx, y = K.fy * p.y() / p.z() + K.cy;
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
      any = true;
    };
    for (int k = 0; k < 8; ++k) {
      if (corner[k].z() >= near) take(corner[k]);
      for (int bit = 1; bit < 8; bit <<= 1) {
        const int j = k | bit;
        if (j == k) continue;
        const Eigen::Vector3d& p = corner[k];
        const Eigen::Vector3d& q = corner[j];
        if ((p.z() < near) != (q.z() < near)) {
          const double s = (near - p.z()) / (q.z() - p.z());
          Eigen::Vector3d m = p + s * (q - p);
          m.z() = near;
          take(m);
        }
      }
    }
    if (!any) return;
    // One pixel of margin: sub-pixel rays reach half a pixel beyond a pixel centre.
    const double lim = 1e6;
    xmin = std::clamp(xmin, -lim, lim);
    xmax = std::clamp(xmax, -lim, lim);
    ymin = std::clamp(ymin, -lim, lim);
    ymax = std::clamp(ymax, -lim, lim);
    Prim p;
    p.x0 = std::max(0, static_cast<int>(std::floor(xmin)) - 1);
    p.x1 = std::min(K.width - 1, static_cast<int>(std::ceil(xmax)) + 1);
    p.y0 = std::max(0, static_cast<int>(std::floor(ymin)) - 1);
    p.y1 = std::min(K.height - 1, static_cast<int>(std::ceil(ymax)) + 1);
    if (p.x0 > p.x1 || p.y0 > p.y1) return;
    p.kind = f.kind;
    p.capsule = f.capsule;
    p.index = index;
    p.half = f.half.cast<float>();
    p.radius = static_cast<float>(f.radius);
    p.local_to_world = f.M;
    p.centre_world = f.c;
    p.rotation = f.R;
    p.rotation_f = f.R.cast<float>();
    if (f.kind == PrimitiveKind::kEllipsoid) p.inv_radii = f.half.cwiseInverse().cast<float>();
    p.material = f.material;
    p.ellipsoid = f.ellipsoid;
    p.textured = (f.material != nullptr && f.material->texture != nullptr) ||
                 (f.ellipsoid != nullptr && f.ellipsoid->face_texture != nullptr);
    const Eigen::Matrix3d Minv = f.M.inverse();
    p.o = (Minv * (cam - f.c)).cast<float>();
    if (f.kind == PrimitiveKind::kBox) {
      p.n_faces = 0;
      for (int i = 0; i < 3; ++i) {
        if (p.o[i] > p.half[i]) p.faces[p.n_faces++] = 2 * i;
        if (p.o[i] < -p.half[i]) p.faces[p.n_faces++] = 2 * i + 1;
      }
      if (p.n_faces == 0) p.n_faces = -1;  // camera inside: slab test
    }
    const Eigen::Matrix3d Lo = Minv * Rwo;  // optical direction -> local direction
    Eigen::Vector3d base, ex, ey;
    rays_.affine_map(Lo, base, ex, ey);
    p.ex = ex.cast<float>();
    p.ey = ey.cast<float>();
    p.base = base.cast<float>();
    prims_.push_back(p);
  };
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) add(frame_of(scene.boxes[i]), static_cast<int>(i));
  for (std::size_t i = 0; i < scene.cylinders.size(); ++i) add(frame_of(scene.cylinders[i]), static_cast<int>(i));
  for (std::size_t i = 0; i < scene.ellipsoids.size(); ++i) add(frame_of(scene.ellipsoids[i]), static_cast<int>(i));

  // Per-tile candidate lists (CSR).
  tiles_x_ = (K.width + kTileW - 1) / kTileW;
  tiles_y_ = (K.height + kTileH - 1) / kTileH;
  const std::size_t n_tiles = static_cast<std::size_t>(tiles_x_) * tiles_y_;
  tile_start_.assign(n_tiles + 1, 0);
  for (const Prim& p : prims_)
    for (int ty = p.y0 / kTileH; ty <= p.y1 / kTileH; ++ty)
      for (int tx = p.x0 / kTileW; tx <= p.x1 / kTileW; ++tx) ++tile_start_[static_cast<std::size_t>(ty) * tiles_x_ + tx + 1];
  for (std::size_t i = 0; i < n_tiles; ++i) tile_start_[i + 1] += tile_start_[i];
  tile_prims_.resize(tile_start_[n_tiles]);
  std::vector<std::uint32_t>& fill = fill_;  // NOLINT
  fill.assign(tile_start_.begin(), tile_start_.end() - 1);
  for (std::uint32_t k = 0; k < prims_.size(); ++k) {
    const Prim& p = prims_[k];
    for (int ty = p.y0 / kTileH; ty <= p.y1 / kTileH; ++ty)
      for (int tx = p.x0 / kTileW; tx <= p.x1 / kTileW; ++tx) tile_prims_[fill[static_cast<std::size_t>(ty) * tiles_x_ + tx]++] = k;
  }
}

double ImageCaster::mean_candidates_per_tile() const {
  const std::size_t n = tile_start_.empty() ? 0 : tile_start_.size() - 1;
  return n ? static_cast<double>(tile_prims_.size()) / static_cast<double>(n) : 0.0;
}

float ImageCaster::floor_depth(float x, float y) const {
  if (!floor_) return std::numeric_limits<float>::infinity();
  const float dz = floor_base_ + x * floor_ex_ + y * floor_ey_;
  if (!(dz < 0.f)) return std::numeric_limits<float>::infinity();
  const float t = -cam_w_.z() / dz;
  return t >= kNearM ? t : std::numeric_limits<float>::infinity();
}

namespace {

// ---- per-row spans -------------------------------------------------------------------
// Every per-pixel test below is exact as before; the spans only skip pixels of a row
// that provably fail it. A constraint c + g x <= 0 (or a quadratic disc(x) >= 0) is
// solved in double from the same float coefficients the pixel test uses, with a slack
// larger than the float test's rounding error plus one pixel, so no pixel that could
// pass the float test is skipped (the images are bit for bit those of the full scan).

// Clips [lo, hi] by c + g x <= 0 (err: bound of the float evaluation error of c + g x).
inline void clip_linear(double c, double g, double err, double& lo, double& hi) {
  if (g > 0.0) {
    hi = std::min(hi, (-c + err) / g + 1.0);
  } else if (g < 0.0) {
    lo = std::max(lo, (-c + err) / g - 1.0);
  } else if (g == 0.0 && c > err) {
    hi = lo - 1.0;  // empty
  }
}

// Clips [lo, hi] to where A x^2 + B x + C >= -err, if that set is an interval (A < 0).
inline void clip_quadratic(double A, double B, double C, double err, double& lo, double& hi) {
  if (!(A < 0.0)) return;
  const double Ce = C + err;
  const double D = B * B - 4.0 * A * Ce;
  if (D < 0.0) {
    hi = lo - 1.0;
    return;
  }
  const double sq = std::sqrt(D);
  const double inv = 0.5 / A;  // the +-1 px margins cover its rounding
  const double r1 = (-B + sq) * inv, r2 = (-B - sq) * inv;
  lo = std::max(lo, std::min(r1, r2) - 1.0);
  hi = std::min(hi, std::max(r1, r2) + 1.0);
}

// Row span of a 2-D or 3-D "ray meets a round quadric" test disc = (o.d)^2 - |d|^2 c >= 0
// (c = |o|^2 - r^2 > 0: origin outside), d = drow + x ex over the first `dims`
// components. Clips [lo, hi] (pixel x) to where disc can be >= 0 in float.
inline void clip_round(const Eigen::Vector3f& o, const Eigen::Vector3f& drow, const Eigen::Vector3f& ex, int dims,
                       double c, double& lo, double& hi) {
  if (!(c > 0.0)) return;
  double b0 = 0, b1 = 0, a0 = 0, a1 = 0, a2 = 0, oo = 0;
  for (int k = 0; k < dims; ++k) {
    const double ok = o[k], dk = drow[k], ek = ex[k];
    b0 += ok * dk;
    b1 += ok * ek;
    a0 += dk * dk;
    a1 += dk * ek;
    a2 += ek * ek;
    oo += ok * ok;
  }
  const double A = b1 * b1 - c * a2, B = 2.0 * (b0 * b1 - c * a1), C = b0 * b0 - c * a0;
  // |d|^2 is largest at an end of the span; the float disc's error is below
  // ~1e-6 |d|^2 (|o|^2 + c) (cancellation near the silhouette); 1e-4 is ample.
  const double amax = std::max(a0 + 2.0 * a1 * lo + a2 * lo * lo, a0 + 2.0 * a1 * hi + a2 * hi * hi);
  clip_quadratic(A, B, C, 1e-4 * amax * (oo + c) + 1e-30, lo, hi);
}

inline bool to_int_span(double lo, double hi, int xa, int xb, int& a, int& b) {
  if (!(lo <= hi)) return false;
  a = lo <= xa ? xa : static_cast<int>(std::max<double>(xa, std::floor(lo)));
  b = hi >= xb ? xb : static_cast<int>(std::min<double>(xb, std::ceil(hi)));
  return a <= b;
}

// The rows ya..yb of one primitive over a rectangle of one tile: span(drow, lo, hi)
// narrows each row to the pixels [sa, sb] that can hit, then row(drow, depth_row,
// slot_row, sa, sb) tests them.
template <class SpanFn, class RowFn>
inline void for_each_span(const ImageCaster::Prim& p, int xa, int xb, int ya, int yb, int width, float* depth,
                          std::uint32_t* slot, SpanFn&& span, RowFn&& row) {
  for (int y = ya; y <= yb; ++y) {
    const Eigen::Vector3f drow = p.base + static_cast<float>(y) * p.ey;
    double lo = xa, hi = xb;
    span(drow, lo, hi);
    int sa, sb;
    if (!to_int_span(lo, hi, xa, xb, sa, sb)) continue;
    row(drow, depth + static_cast<std::size_t>(y) * width, slot + static_cast<std::size_t>(y) * width, sa, sb);
  }
}

// The pixels x = from..to of one row, with the primitive's intersection routine fn.
template <class HitFn>
inline void scalar_pixels(const ImageCaster::Prim& p, std::uint32_t idx, const Eigen::Vector3f& drow,
                          float* drow_depth, std::uint32_t* drow_slot, int from, int to, HitFn&& fn) {
  for (int x = from; x <= to; ++x) {
    const Eigen::Vector3f d = drow + static_cast<float>(x) * p.ex;
    float t;
    int part = 0;
    if (fn(d, drow_depth[x], t, part)) {
      drow_depth[x] = t;
      drow_slot[x] = (idx << 3) | static_cast<std::uint32_t>(part);
    }
  }
}

// Pixel loop of one primitive over a rectangle of one tile, with the intersection
// routine inlined per kind; span(drow, lo, hi) narrows each row.
template <class SpanFn, class HitFn>
inline void scan_rect(const ImageCaster::Prim& p, std::uint32_t idx, int xa, int xb, int ya, int yb, int width,
                      float* depth, std::uint32_t* slot, SpanFn&& span, HitFn&& fn) {
  for_each_span(p, xa, xb, ya, yb, width, depth, slot, span,
                [&](const Eigen::Vector3f& drow, float* drow_depth, std::uint32_t* drow_slot, int sa, int sb) {
                  scalar_pixels(p, idx, drow, drow_depth, drow_slot, sa, sb, fn);
                });
}

#if defined(__SSE2__)
// SSE2 versions of scan_rect for ellipsoids (unit sphere) and capsules: 4 pixels per step
// with exactly the float operations of hit_sphere / hit_cylinder, in the same order
// (Eigen's 3-term sums are x0 + (x1 + x2)), and the same comparisons (NaN lanes fail as
// the scalar tests do), so depth and slot are bit for bit those of the scalar loop. The
// row spans are the scalar ones; the last 1-3 pixels of a span use the scalar loop.
struct Lanes3 {
  __m128 x, y, z;
};
inline Lanes3 lane_dirs(const Eigen::Vector3f& drow, const Eigen::Vector3f& ex, __m128 vx) {
  return {_mm_add_ps(_mm_set1_ps(drow.x()), _mm_mul_ps(vx, _mm_set1_ps(ex.x()))),
          _mm_add_ps(_mm_set1_ps(drow.y()), _mm_mul_ps(vx, _mm_set1_ps(ex.y()))),
          _mm_add_ps(_mm_set1_ps(drow.z()), _mm_mul_ps(vx, _mm_set1_ps(ex.z())))};
}
inline __m128 neg_ps(__m128 v) { return _mm_xor_ps(v, _mm_castsi128_ps(_mm_set1_epi32(static_cast<int>(0x80000000u)))); }
inline __m128 select_ps(__m128 m, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); }

// hit_sphere(o, d, cz, rad, near, tmax, t) for 4 directions; oc = (o.x, o.y, o.z - cz),
// c = |oc|^2 - rad^2 (scalar, as hit_sphere computes it). Returns the lane mask of hits.
inline __m128 sphere4(const Lanes3& d, float ocx, float ocy, float ocz, float c, __m128 tmax, __m128& t) {
  const __m128 vnear = _mm_set1_ps(ImageCaster::kNearM);
  const __m128 a = _mm_add_ps(_mm_mul_ps(d.x, d.x), _mm_add_ps(_mm_mul_ps(d.y, d.y), _mm_mul_ps(d.z, d.z)));
  const __m128 b = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(ocx), d.x),
                              _mm_add_ps(_mm_mul_ps(_mm_set1_ps(ocy), d.y), _mm_mul_ps(_mm_set1_ps(ocz), d.z)));
  const __m128 disc = _mm_sub_ps(_mm_mul_ps(b, b), _mm_mul_ps(a, _mm_set1_ps(c)));
  __m128 ok = _mm_cmpnlt_ps(disc, _mm_setzero_ps());
  if (_mm_movemask_ps(ok) == 0) return ok;
  const __m128 s = _mm_sqrt_ps(disc);
  const __m128 nb = neg_ps(b);
  const __m128 t0 = _mm_div_ps(_mm_sub_ps(nb, s), a);
  const __m128 t1 = _mm_div_ps(_mm_add_ps(nb, s), a);
  const __m128 tt = select_ps(_mm_cmplt_ps(t0, vnear), t1, t0);
  ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpnlt_ps(tt, vnear), _mm_cmpngt_ps(tt, tmax)));
  t = tt;
  return ok;
}

inline void store4(float* drow, std::uint32_t* srow, int x, __m128 ok, __m128 t, __m128i code) {
  const __m128 dold = _mm_loadu_ps(drow + x);
  _mm_storeu_ps(drow + x, select_ps(ok, t, dold));
  const __m128i oki = _mm_castps_si128(ok);
  const __m128i sold = _mm_loadu_si128(reinterpret_cast<const __m128i*>(srow + x));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(srow + x), _mm_or_si128(_mm_and_si128(oki, code), _mm_andnot_si128(oki, sold)));
}

// The rows ya..yb of one round primitive: per row its x span (span), then 4 pixels per
// step with quad(d, depth_row, slot_row, x) on the lanes' ray directions, and the last
// 1-3 pixels of the span with the scalar test fn.
template <class SpanFn, class QuadFn, class HitFn>
inline void scan_rows_sse(const ImageCaster::Prim& p, std::uint32_t idx, int xa, int xb, int ya, int yb, int width,
                          float* depth, std::uint32_t* slot, SpanFn&& span, QuadFn&& quad, HitFn&& fn) {
  for_each_span(p, xa, xb, ya, yb, width, depth, slot, span,
                [&](const Eigen::Vector3f& drow, float* drow_depth, std::uint32_t* drow_slot, int sa, int sb) {
                  int x = sa;
                  for (; x + 3 <= sb; x += 4) {
                    const __m128 vx = _mm_setr_ps(static_cast<float>(x), static_cast<float>(x + 1),
                                                  static_cast<float>(x + 2), static_cast<float>(x + 3));
                    quad(lane_dirs(drow, p.ex, vx), drow_depth, drow_slot, x);
                  }
                  scalar_pixels(p, idx, drow, drow_depth, drow_slot, x, sb, fn);
                });
}

template <class SpanFn, class HitFn>
inline void scan_ellipsoid_sse(const ImageCaster::Prim& p, std::uint32_t idx, int xa, int xb, int ya, int yb, int width,
                               float* depth, std::uint32_t* slot, SpanFn&& span, HitFn&& fn) {
  const Eigen::Vector3f& o = p.o;
  const float ocz = o.z() - 0.f;
  const float c = (o.x() * o.x() + (o.y() * o.y() + ocz * ocz)) - 1.f * 1.f;
  const __m128i vcode = _mm_set1_epi32(static_cast<int>(idx << 3));
  scan_rows_sse(p, idx, xa, xb, ya, yb, width, depth, slot, span,
                [&](const Lanes3& d, float* drow_depth, std::uint32_t* drow_slot, int x) {
                  __m128 t = _mm_setzero_ps();
                  const __m128 ok = sphere4(d, o.x(), o.y(), ocz, c, _mm_loadu_ps(drow_depth + x), t);
                  if (_mm_movemask_ps(ok) == 0) return;
                  store4(drow_depth, drow_slot, x, ok, t, vcode);
                }, fn);
}

// hit_cylinder<float>(o, d, r, hl, capsule = true, near, tmax) for 4 pixels per step.
template <class SpanFn, class HitFn>
inline void scan_capsule_sse(const ImageCaster::Prim& p, std::uint32_t idx, int xa, int xb, int ya, int yb, int width,
                             float* depth, std::uint32_t* slot, SpanFn&& span, HitFn&& fn) {
  const Eigen::Vector3f& o = p.o;
  const float r = p.radius, hl = p.half.z();
  const float c = o.x() * o.x() + o.y() * o.y() - r * r;  // hit_cylinder's c
  const bool outside = c > 0.f;
  // the end spheres: oc = (o.x, o.y, o.z - cz), c = |oc|^2 - r^2
  const float ocza = o.z() - (-hl), oczb = o.z() - hl;
  const float ca = (o.x() * o.x() + (o.y() * o.y() + ocza * ocza)) - r * r;
  const float cb = (o.x() * o.x() + (o.y() * o.y() + oczb * oczb)) - r * r;
  const __m128 vnear = _mm_set1_ps(ImageCaster::kNearM), vzero = _mm_setzero_ps();
  const __m128 vox = _mm_set1_ps(o.x()), voy = _mm_set1_ps(o.y()), voz = _mm_set1_ps(o.z());
  const __m128 vc = _mm_set1_ps(c), vhl = _mm_set1_ps(hl), vnhl = _mm_set1_ps(-hl);
  const __m128i vside = _mm_set1_epi32(static_cast<int>((idx << 3) | kCylSide));
  const __m128i vpa = _mm_set1_epi32(static_cast<int>((idx << 3) | kCylEndA));
  const __m128i vpb = _mm_set1_epi32(static_cast<int>((idx << 3) | kCylEndB));
  auto quad = [&](const Lanes3& d, float* drow_depth, std::uint32_t* drow_slot, int x) {
    const __m128 tmax = _mm_loadu_ps(drow_depth + x);
    // side of the infinite cylinder
    const __m128 a = _mm_add_ps(_mm_mul_ps(d.x, d.x), _mm_mul_ps(d.y, d.y));
    const __m128 valid = _mm_cmpgt_ps(a, vzero);
    const __m128 b = _mm_add_ps(_mm_mul_ps(vox, d.x), _mm_mul_ps(voy, d.y));
    const __m128 disc = _mm_sub_ps(_mm_mul_ps(b, b), _mm_mul_ps(a, vc));
    const __m128 rejected = _mm_and_ps(valid, _mm_cmplt_ps(disc, vzero));
    const int live = ~_mm_movemask_ps(rejected) & 0xF;
    if (live == 0) return;
    const __m128 s = _mm_sqrt_ps(disc);
    const __m128 nb = neg_ps(b);
    const __m128 tc0 = _mm_div_ps(_mm_sub_ps(nb, s), a);
    const __m128 z0 = _mm_add_ps(voz, _mm_mul_ps(tc0, d.z));
    const __m128 pass0 = _mm_and_ps(
        valid, _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(tc0, vnear), _mm_cmple_ps(tc0, tmax)),
                          _mm_and_ps(_mm_cmpge_ps(z0, vnhl), _mm_cmple_ps(z0, vhl))));
    __m128 best, hit;
    __m128i code = vside;
    __m128 done = outside ? pass0 : vzero;  // entered through the side from outside: final
    if (outside && ((_mm_movemask_ps(pass0) | ~live) & 0xF) == 0xF) {  // every live lane is final
      store4(drow_depth, drow_slot, x, pass0, tc0, vside);
      return;
    }
    {
      const __m128 tc1 = _mm_div_ps(_mm_add_ps(nb, s), a);
      const __m128 z1 = _mm_add_ps(voz, _mm_mul_ps(tc1, d.z));
      const __m128 pass1 = _mm_and_ps(
          valid, _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(tc1, vnear), _mm_cmple_ps(tc1, tmax)),
                            _mm_and_ps(_mm_cmpge_ps(z1, vnhl), _mm_cmple_ps(z1, vhl))));
      best = select_ps(pass0, tc0, select_ps(pass1, tc1, tmax));
      hit = _mm_or_ps(pass0, pass1);
    }
    // end spheres (only where not final)
    __m128 ts = vzero;
    __m128 okA = sphere4(d, o.x(), o.y(), ocza, ca, best, ts);
    okA = _mm_and_ps(okA, _mm_cmple_ps(_mm_add_ps(voz, _mm_mul_ps(ts, d.z)), vnhl));
    best = select_ps(okA, ts, best);
    code = _mm_or_si128(_mm_and_si128(_mm_castps_si128(okA), vpa), _mm_andnot_si128(_mm_castps_si128(okA), code));
    hit = _mm_or_ps(hit, okA);
    __m128 okB = sphere4(d, o.x(), o.y(), oczb, cb, best, ts);
    okB = _mm_and_ps(okB, _mm_cmpge_ps(_mm_add_ps(voz, _mm_mul_ps(ts, d.z)), vhl));
    best = select_ps(okB, ts, best);
    code = _mm_or_si128(_mm_and_si128(_mm_castps_si128(okB), vpb), _mm_andnot_si128(_mm_castps_si128(okB), code));
    hit = _mm_or_ps(hit, okB);
    // final lanes keep their side hit; rejected lanes nothing
    best = select_ps(done, tc0, best);
    code = _mm_or_si128(_mm_and_si128(_mm_castps_si128(done), vside), _mm_andnot_si128(_mm_castps_si128(done), code));
    hit = _mm_andnot_ps(rejected, _mm_or_ps(done, hit));
    if (_mm_movemask_ps(hit) == 0) return;
    store4(drow_depth, drow_slot, x, hit, best, code);
  };
  scan_rows_sse(p, idx, xa, xb, ya, yb, width, depth, slot, span, quad, fn);
}
#endif

// Box seen from outside, rasteriser style: for a camera-facing face on axis i (x_i = s h_i)
// and the other axes j, l, the quantities D = s d_i, P_j = o_j d_i + (s h_i - o_i) d_j and
// P_l are linear in the pixel coordinates (d is). The ray hits the face iff D < 0,
// |P_j| <= h_j |d_i| and |P_l| <= h_l |d_i|, at t = (s h_i - o_i) / d_i. Equivalent to
// hit_box_outside, with three multiply-adds per pixel and no division on misses.
// Per row, the five linear conditions (D < 0, +-P_j + h_j D <= 0, +-P_l + h_l D <= 0)
// give the span of x that can hit the face (clip_linear).
inline void scan_box_faces(const ImageCaster::Prim& p, std::uint32_t idx, int xa, int xb, int ya, int yb, int width,
                           float* depth, std::uint32_t* slot) {
  for (int k = 0; k < p.n_faces; ++k) {
    const int f = p.faces[k];
    const int i = f >> 1;
    const float s = (f & 1) ? -1.f : 1.f;
    const int j = i == 0 ? 1 : 0, l = i == 2 ? 1 : 2;
    const float num = s * p.half[i] - p.o[i];
    const float hj = p.half[j], hl = p.half[l];
    // linear coefficients (value at pixel (0,0), per x, per y)
    const float di0 = p.base[i], dix = p.ex[i], diy = p.ey[i];
    const float pj0 = p.o[j] * di0 + num * p.base[j], pjx = p.o[j] * dix + num * p.ex[j],
                pjy = p.o[j] * diy + num * p.ey[j];
    const float pl0 = p.o[l] * di0 + num * p.base[l], plx = p.o[l] * dix + num * p.ex[l],
                ply = p.o[l] * diy + num * p.ey[l];
    const std::uint32_t code = (idx << 3) | static_cast<std::uint32_t>(f);
    const double xm = std::max(std::abs(xa), std::abs(xb));
    for (int y = ya; y <= yb; ++y) {
      const float fy = static_cast<float>(y);
      const float di_r = di0 + fy * diy, pj_r = pj0 + fy * pjy, pl_r = pl0 + fy * ply;
      // span
      double lo = xa, hi = xb;
      {
        const double sd = s, dr = di_r, dx = dix;
        const double mi = std::abs(dr) + xm * std::abs(dx);  // |d_i| bound over the row
        const double mj = std::abs(double(pj_r)) + xm * std::abs(double(pjx));
        const double ml = std::abs(double(pl_r)) + xm * std::abs(double(plx));
        const double ej = 1e-5 * (mj + hj * mi) + 1e-30, el = 1e-5 * (ml + hl * mi) + 1e-30;
        clip_linear(sd * dr, sd * dx, 1e-5 * mi, lo, hi);
        clip_linear(double(pj_r) + hj * sd * dr, double(pjx) + hj * sd * dx, ej, lo, hi);
        clip_linear(-double(pj_r) + hj * sd * dr, -double(pjx) + hj * sd * dx, ej, lo, hi);
        clip_linear(double(pl_r) + hl * sd * dr, double(plx) + hl * sd * dx, el, lo, hi);
        clip_linear(-double(pl_r) + hl * sd * dr, -double(plx) + hl * sd * dx, el, lo, hi);
      }
      int sa, sb;
      if (!to_int_span(lo, hi, xa, xb, sa, sb)) continue;
      float* drow = depth + static_cast<std::size_t>(y) * width;
      std::uint32_t* srow = slot + static_cast<std::size_t>(y) * width;
      int x = sa;
#if defined(__SSE2__)
      {
        // 4 pixels per step, the same float operations as the scalar loop below.
        const __m128 vs = _mm_set1_ps(s), vdi_r = _mm_set1_ps(di_r), vdix = _mm_set1_ps(dix);
        const __m128 vpj_r = _mm_set1_ps(pj_r), vpjx = _mm_set1_ps(pjx), vpl_r = _mm_set1_ps(pl_r),
                     vplx = _mm_set1_ps(plx);
        const __m128 vhj = _mm_set1_ps(hj), vhl = _mm_set1_ps(hl), vnum = _mm_set1_ps(num);
        const __m128 vnear = _mm_set1_ps(ImageCaster::kNearM), vzero = _mm_setzero_ps();
        const __m128 vabs = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
        const __m128i vcode = _mm_set1_epi32(static_cast<int>(code));
        __m128 vx = _mm_setr_ps(static_cast<float>(x), static_cast<float>(x + 1), static_cast<float>(x + 2),
                                static_cast<float>(x + 3));
        const __m128 vfour = _mm_set1_ps(4.f);
        for (; x + 3 <= sb; x += 4, vx = _mm_add_ps(vx, vfour)) {
          const __m128 di = _mm_add_ps(vdi_r, _mm_mul_ps(vx, vdix));
          __m128 ok = _mm_cmplt_ps(_mm_mul_ps(vs, di), vzero);
          const __m128 adi = _mm_and_ps(di, vabs);
          const __m128 aj = _mm_and_ps(_mm_add_ps(vpj_r, _mm_mul_ps(vx, vpjx)), vabs);
          const __m128 al = _mm_and_ps(_mm_add_ps(vpl_r, _mm_mul_ps(vx, vplx)), vabs);
          ok = _mm_and_ps(ok, _mm_cmpngt_ps(aj, _mm_mul_ps(vhj, adi)));
          ok = _mm_and_ps(ok, _mm_cmpngt_ps(al, _mm_mul_ps(vhl, adi)));
          if (_mm_movemask_ps(ok) == 0) continue;
          const __m128 t = _mm_div_ps(vnum, di);
          const __m128 dold = _mm_loadu_ps(drow + x);
          ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpge_ps(t, vnear), _mm_cmplt_ps(t, dold)));
          _mm_storeu_ps(drow + x, _mm_or_ps(_mm_and_ps(ok, t), _mm_andnot_ps(ok, dold)));
          const __m128i oki = _mm_castps_si128(ok);
          const __m128i sold = _mm_loadu_si128(reinterpret_cast<const __m128i*>(srow + x));
          _mm_storeu_si128(reinterpret_cast<__m128i*>(srow + x),
                           _mm_or_si128(_mm_and_si128(oki, vcode), _mm_andnot_si128(oki, sold)));
        }
      }
#endif
      for (; x <= sb; ++x) {
        const float fx = static_cast<float>(x);
        const float di = di_r + fx * dix;
        if (s * di >= 0.f) continue;
        const float adi = std::abs(di);
        if (std::abs(pj_r + fx * pjx) > hj * adi || std::abs(pl_r + fx * plx) > hl * adi) continue;
        const float t = num / di;
        if (t >= ImageCaster::kNearM && t < drow[x]) {
          drow[x] = t;
          srow[x] = code;
        }
      }
    }
  }
}

}  // namespace

void ImageCaster::fill_floor(float* depth, std::uint32_t* slot) const {
  const int W = K_.width, H = K_.height;
  const float inf = std::numeric_limits<float>::infinity();
  const float negcz = -cam_w_.z();
  for (int y = 0; y < H; ++y) {
    float* drow = depth + static_cast<std::size_t>(y) * W;
    std::uint32_t* srow = slot + static_cast<std::size_t>(y) * W;
    const float fy = static_cast<float>(y);
    const float yterm = fy * floor_ey_;
    // dz = (base + x ex) + y ey is linear in x: a row whose ends both look clearly
    // upwards (beyond rounding) has no floor pixel.
    const float dz0 = floor_base_ + yterm, dz1 = (floor_base_ + static_cast<float>(W - 1) * floor_ex_) + yterm;
    const float tol = 1e-5f * (std::abs(floor_base_) + std::abs(static_cast<float>(W) * floor_ex_) + std::abs(yterm));
    if (!floor_ || (dz0 > tol && dz1 > tol)) {
      std::fill(drow, drow + W, inf);
      std::fill(srow, srow + W, kNoHit);
      continue;
    }
    int x = 0;
#if defined(__SSE2__)
    {
      const __m128 vb = _mm_set1_ps(floor_base_), vex = _mm_set1_ps(floor_ex_), vy = _mm_set1_ps(yterm);
      const __m128 vnegcz = _mm_set1_ps(negcz), vnear = _mm_set1_ps(kNearM), vinf = _mm_set1_ps(inf);
      const __m128 vzero = _mm_setzero_ps(), vfour = _mm_set1_ps(4.f);
      const __m128i vfloor = _mm_set1_epi32(static_cast<int>(kFloorSlot)), vnohit = _mm_set1_epi32(static_cast<int>(kNoHit));
      __m128 vx = _mm_setr_ps(0.f, 1.f, 2.f, 3.f);
      for (; x + 4 <= W; x += 4) {
        const __m128 dz = _mm_add_ps(_mm_add_ps(vb, _mm_mul_ps(vx, vex)), vy);
        const __m128 t = _mm_div_ps(vnegcz, dz);
        const __m128 ok = _mm_and_ps(_mm_cmplt_ps(dz, vzero), _mm_cmpge_ps(t, vnear));
        _mm_storeu_ps(drow + x, _mm_or_ps(_mm_and_ps(ok, t), _mm_andnot_ps(ok, vinf)));
        const __m128i oki = _mm_castps_si128(ok);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(srow + x),
                         _mm_or_si128(_mm_and_si128(oki, vfloor), _mm_andnot_si128(oki, vnohit)));
        vx = _mm_add_ps(vx, vfour);
      }
    }
#endif
    for (; x < W; ++x) {
      const float dz = (floor_base_ + static_cast<float>(x) * floor_ex_) + yterm;
      const float t = negcz / dz;
      const bool ok = dz < 0.f && t >= kNearM;
      drow[x] = ok ? t : inf;
      srow[x] = ok ? kFloorSlot : kNoHit;
    }
  }
}

void ImageCaster::cast_image(std::vector<float>& depth, std::vector<std::uint32_t>& slot) const {
  const int W = K_.width, H = K_.height;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  depth.resize(n);
  slot.resize(n);
  fill_floor(depth.data(), slot.data());
  const float near = kNearM;
  auto no_span = [](const Eigen::Vector3f&, double&, double&) {};
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      const std::size_t tile = static_cast<std::size_t>(ty) * tiles_x_ + tx;
      const int tx0 = tx * kTileW, ty0 = ty * kTileH;
      const int tx1 = std::min(W - 1, tx0 + kTileW - 1), ty1 = std::min(H - 1, ty0 + kTileH - 1);
      for (std::uint32_t c = tile_start_[tile]; c < tile_start_[tile + 1]; ++c) {
        const std::uint32_t k = tile_prims_[c];
        const Prim& p = prims_[k];
        const int xa = std::max(tx0, p.x0), xb = std::min(tx1, p.x1);
        const int ya = std::max(ty0, p.y0), yb = std::min(ty1, p.y1);
        if (xa > xb || ya > yb) continue;
        const Eigen::Vector3f o = p.o;
        switch (p.kind) {
          case PrimitiveKind::kBox: {
            const Eigen::Vector3f h = p.half;
            if (p.n_faces > 0) {
              scan_box_faces(p, k, xa, xb, ya, yb, W, depth.data(), slot.data());
              break;
            }
            scan_rect(p, k, xa, xb, ya, yb, W, depth.data(), slot.data(), no_span,
                      [&](const Eigen::Vector3f& d, float tmax, float& t, int& part) {
                        return hit_box<float>(o, d, h, near, tmax, t, part);
                      });
            break;
          }
          case PrimitiveKind::kCylinder: {
            const float r = p.radius, hl = p.half.z();
            const bool cap = p.capsule;
            // The infinite cylinder's 2-D test rejects caps and capsule spheres too.
            const double c2 = double(o.x()) * o.x() + double(o.y()) * o.y() - double(r) * r;
            auto span = [&](const Eigen::Vector3f& drow, double& lo, double& hi) {
              clip_round(o, drow, p.ex, 2, c2, lo, hi);
            };
            auto fn = [&](const Eigen::Vector3f& d, float tmax, float& t, int& part) __attribute__((always_inline)) {
              return hit_cylinder<float>(o, d, r, hl, cap, near, tmax, t, part);
            };
#if defined(__SSE2__)
            if (cap && simd_) {
              scan_capsule_sse(p, k, xa, xb, ya, yb, W, depth.data(), slot.data(), span, fn);
              break;
            }
#endif
            scan_rect(p, k, xa, xb, ya, yb, W, depth.data(), slot.data(), span, fn);
            break;
          }
          case PrimitiveKind::kEllipsoid: {
            const double c3 = double(o.x()) * o.x() + double(o.y()) * o.y() + double(o.z()) * o.z() - 1.0;
            auto span = [&](const Eigen::Vector3f& drow, double& lo, double& hi) {
              clip_round(o, drow, p.ex, 3, c3, lo, hi);
            };
            auto fn = [&](const Eigen::Vector3f& d, float tmax, float& t, int& part) __attribute__((always_inline)) {
              part = 0;
              return hit_sphere<float>(o, d, 0.f, 1.f, near, tmax, t);
            };
#if defined(__SSE2__)
            if (simd_) {
              scan_ellipsoid_sse(p, k, xa, xb, ya, yb, W, depth.data(), slot.data(), span, fn);
              break;
            }
#endif
            scan_rect(p, k, xa, xb, ya, yb, W, depth.data(), slot.data(), span, fn);
            break;
          }
          default: break;
        }
      }
    }
  }
}

std::uint32_t ImageCaster::cast_prim(const Prim& p, std::uint32_t idx, float x, float y, float t_max,
                                     float& t) const {
  const Eigen::Vector3f d = p.base + x * p.ex + y * p.ey;
  int part = 0;
  bool ok = false;
  switch (p.kind) {
    case PrimitiveKind::kBox:
      ok = p.n_faces > 0 ? hit_box_outside<float>(p.o, d, p.half, p.faces, p.n_faces, kNearM, t_max, t, part)
                         : hit_box<float>(p.o, d, p.half, kNearM, t_max, t, part);
      break;
    case PrimitiveKind::kCylinder:
      ok = hit_cylinder<float>(p.o, d, p.radius, p.half.z(), p.capsule, kNearM, t_max, t, part);
      break;
    case PrimitiveKind::kEllipsoid: ok = hit_sphere<float>(p.o, d, 0.f, 1.f, kNearM, t_max, t); break;
    default: break;
  }
  return ok ? ((idx << 3) | static_cast<std::uint32_t>(part)) : kNoHit;
}

std::uint32_t ImageCaster::cast(float x, float y, float& depth) const {
  depth = floor_depth(x, y);
  std::uint32_t best = depth < std::numeric_limits<float>::infinity() ? kFloorSlot : kNoHit;
  const int px = std::clamp(static_cast<int>(std::lround(x)), 0, K_.width - 1);
  const int py = std::clamp(static_cast<int>(std::lround(y)), 0, K_.height - 1);
  const std::size_t tile = static_cast<std::size_t>(py / kTileH) * tiles_x_ + px / kTileW;
  for (std::uint32_t c = tile_start_[tile]; c < tile_start_[tile + 1]; ++c) {
    const std::uint32_t k = tile_prims_[c];
    float t;
    const std::uint32_t s = cast_prim(prims_[k], k, x, y, depth, t);
    if (s != kNoHit) {
      depth = t;
      best = s;
    }
  }
  return best;
}

std::uint32_t ImageCaster::cast_slot(std::uint32_t slot, float x, float y, float& depth) const {
  if (slot == kFloorSlot) {
    depth = floor_depth(x, y);
    return depth < std::numeric_limits<float>::infinity() ? kFloorSlot : kNoHit;
  }
  if (slot == kNoHit) return kNoHit;
  const std::uint32_t k = slot >> 3;
  return cast_prim(prims_[k], k, x, y, std::numeric_limits<float>::infinity(), depth);
}

namespace {
// p.o + depth * (p.base + x p.ex + y p.ey) in float, per coefficient as Eigen evaluates
// that expression (the same operations in the same order), then exactly to double.
// Written out: g++ kept Eigen's cast assignment out of line in the renderers' hot path.
inline Eigen::Vector3d local_point(const ImageCaster::Prim& p, float x, float y, float depth) {
  return {static_cast<double>(p.o.x() + depth * ((p.base.x() + x * p.ex.x()) + y * p.ey.x())),
          static_cast<double>(p.o.y() + depth * ((p.base.y() + x * p.ex.y()) + y * p.ey.y())),
          static_cast<double>(p.o.z() + depth * ((p.base.z() + x * p.ex.z()) + y * p.ey.z()))};
}
}  // namespace

SurfaceSample ImageCaster::surface(std::uint32_t slot, float x, float y, float depth, double footprint_m,
                                   Eigen::Vector3d* normal) const {
  const Prim& p = prims_[slot >> 3];
  const int part = static_cast<int>(slot & 7u);
  if (p.kind == PrimitiveKind::kBox && p.material != nullptr && p.material->texture != nullptr) {
    // finish()'s u, v, u_span_m and normal, sample_surface's lookup: the same operations
    const Eigen::Vector3d q = local_point(p, x, y, depth);
    const Eigen::Vector3d half = p.half.cast<double>();
    // q / max(half, 1e-12) as finish() (Eigen's cwiseMax is std::max), only the two
    // components the face's u, v use
    auto qn = [&](int k) { return q[k] / std::max(half[k], 1e-12); };
    double u, v;
    switch (part) {
      case kFacePosX: u = 0.5 + 0.5 * qn(1); v = 0.5 - 0.5 * qn(2); break;
      case kFaceNegX: u = 0.5 - 0.5 * qn(1); v = 0.5 - 0.5 * qn(2); break;
      case kFacePosY: u = 0.5 - 0.5 * qn(0); v = 0.5 - 0.5 * qn(2); break;
      case kFaceNegY: u = 0.5 + 0.5 * qn(0); v = 0.5 - 0.5 * qn(2); break;
      case kFacePosZ: u = 0.5 + 0.5 * qn(1); v = 0.5 + 0.5 * qn(0); break;
      default: u = 0.5 + 0.5 * qn(1); v = 0.5 - 0.5 * qn(0); break;
    }
    const double u_span = 2.0 * ((part == kFacePosX || part == kFaceNegX || part >= kFacePosZ) ? half.y() : half.x());
    if (normal != nullptr) {
      Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
      n_local[part / 2] = (part % 2 == 0) ? 1.0 : -1.0;
      *normal = p.rotation * n_local;
    }
    const Material& m = *p.material;
    SurfaceSample s;
    s.b = m.colour.b;
    s.g = m.colour.g;
    s.r = m.colour.r;
    const double tpp = footprint_m * m.texture->width / std::max(u_span, 1e-6);
    if (sample_texture_filtered(*m.texture, std::clamp(u, 0.0, 1.0), std::clamp(v, 0.0, 1.0), tpp, s.b, s.g, s.r))
      s.nir = nir_of(s.b, s.g, s.r);
    return s;
  }
  if (p.kind == PrimitiveKind::kEllipsoid && p.material != nullptr && p.ellipsoid != nullptr &&
      p.ellipsoid->face_texture != nullptr) {
    // finish()'s local point and normal, sample_surface's face lookup
    const Eigen::Vector3d q = local_point(p, x, y, depth);
    const Eigen::Vector3d half = p.half.cast<double>();
    if (normal != nullptr) *normal = (p.rotation * q.cwiseQuotient(half)).normalized();
    SurfaceSample s;
    s.b = p.material->colour.b;
    s.g = p.material->colour.g;
    s.r = p.material->colour.r;
    sample_face(*p.ellipsoid, q.cwiseProduct(half), footprint_m, s);
    return s;
  }
  const Hit h = hit(slot, x, y, depth, false, false);
  if (normal != nullptr) *normal = h.normal;
  return sample_surface(h, footprint_m);
}

Eigen::Vector3f ImageCaster::direction_world(float x, float y) const {
  const Eigen::Vector3f d = rays_.direction(x, y).cast<float>();
  return R_wo_ * d;
}

Eigen::Vector3f ImageCaster::normal_world(std::uint32_t slot, float x, float y, float depth) const {
  if (slot == kFloorSlot || slot == kNoHit) return Eigen::Vector3f::UnitZ();
  const Prim& p = prims_[slot >> 3];
  const int part = static_cast<int>(slot & 7u);
  switch (p.kind) {
    case PrimitiveKind::kBox: {
      const int axis = part / 2;
      const float sgn = (part % 2 == 0) ? 1.f : -1.f;
      return sgn * p.rotation_f.col(axis);
    }
    case PrimitiveKind::kCylinder: {
      const Eigen::Vector3f q = p.o + depth * (p.base + x * p.ex + y * p.ey);
      Eigen::Vector3f n;
      if (part == kCylSide) {
        n = Eigen::Vector3f(q.x(), q.y(), 0.f);
      } else if (p.capsule) {
        n = Eigen::Vector3f(q.x(), q.y(), q.z() - (part == kCylEndA ? -p.half.z() : p.half.z()));
      } else {
        n = Eigen::Vector3f(0.f, 0.f, part == kCylEndA ? -1.f : 1.f);
      }
      const float nn = n.norm();
      return p.rotation_f * (nn > 0.f ? Eigen::Vector3f(n / nn) : Eigen::Vector3f::UnitZ());
    }
    case PrimitiveKind::kEllipsoid: {
      const Eigen::Vector3f q = p.o + depth * (p.base + x * p.ex + y * p.ey);
      return (p.rotation_f * q.cwiseProduct(p.inv_radii)).normalized();
    }
    default: return Eigen::Vector3f::UnitZ();
  }
}


Hit ImageCaster::hit(std::uint32_t slot, float x, float y, float depth, bool face_uv, bool with_point) const {
  Hit h;
  if (slot == kNoHit) return h;
  if (slot == kFloorSlot) {
    const Eigen::Vector3d dir = direction_world(x, y).cast<double>();
    Ray r{world_T_optical_.translation(), dir};
    intersect_floor(scene_->floor_material, r, 0.0, std::numeric_limits<double>::infinity(), h);
    return h;
  }
  const Prim& p = prims_[slot >> 3];
  // The prepared primitive's members by reference (the same values a Frame would hold).
  const PrimFrame f{p.kind,     p.local_to_world, p.rotation, p.centre_world, p.half.cast<double>(),
                    p.radius,   p.capsule,        p.material, p.ellipsoid};
  const Eigen::Vector3d q = local_point(p, x, y, depth);
  finish(f, q, static_cast<int>(slot & 7u), depth, h, face_uv, with_point);
  h.index = p.index;
  return h;
}

}  // namespace att::sim
