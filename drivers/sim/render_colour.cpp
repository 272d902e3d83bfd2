// Colour camera renderer: one ray per pixel centre through a pinhole camera
// (fx = fy from the horizontal FoV, principal point at the image centre), nearest hit
// from ImageCaster, base colour from the material or its texture (bilinear; face photos
// on head ellipsoids, see sample_surface), Lambert shading
//   c = base * (ambient + diffuse * max(0, n . -light.direction))
// and additive pixel noise: sd = p.noise_sd grey levels, independently per channel,
// drawn from a fixed table of normal samples at an offset chosen per row from noise_seed
// (deterministic, no RNG state). Pixels that hit nothing are black.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "drivers/sim/raycast.hpp"
#include "drivers/sim/render.hpp"

namespace att::sim {
namespace {

constexpr std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

constexpr std::size_t kTableSize = 1u << 16;
constexpr float kTableScale = 16.f;  // table holds round(16 * N(0,1)), clamped to int8
const std::array<std::int8_t, kTableSize>& noise_table() {
  static const std::array<std::int8_t, kTableSize> table = [] {
    std::array<std::int8_t, kTableSize> t{};
    std::uint64_t s = 0xC0105u;
    for (std::size_t i = 0; i < kTableSize; i += 2) {
      s = mix(s);
      const double u1 = (static_cast<double>(s >> 11) + 1.0) * 0x1.0p-53;
      s = mix(s);
      const double u2 = static_cast<double>(s >> 11) * 0x1.0p-53;
      const double r = std::sqrt(-2.0 * std::log(u1));
      const double a = 6.283185307179586 * u2;
      t[i] = static_cast<std::int8_t>(std::clamp(std::lround(kTableScale * r * std::cos(a)), -127L, 127L));
      t[i + 1] = static_cast<std::int8_t>(std::clamp(std::lround(kTableScale * r * std::sin(a)), -127L, 127L));
    }
    return t;
  }();
  return table;
}

// 8 bytes, b g r first: a flat pixel is written with one 8-byte copy (the 4th value
// lands on the next pixel's b, which that pixel overwrites; the row has one spare entry).
struct FlatColour {
  std::int16_t b = 0, g = 0, r = 0;
  std::int16_t flat = 0;  ///< 1: the colour is the pixel's (untextured, constant normal)
};
static_assert(sizeof(FlatColour) == 4 * sizeof(std::int16_t));

struct ColourScratch {
  ImageCaster caster;
  std::vector<FlatColour> flat;   // per slot, see render_colour
  std::vector<std::int16_t> row;  // rounded colour of one row, 3 per pixel
  std::vector<Eigen::Vector3f> light_local;  // light direction in each primitive's frame
  std::vector<float> box_ndl;  // textured box faces: normal . light per slot (constant per face)
  std::vector<float> t;
  std::vector<std::uint32_t> slot;
  double noise_sd = -1;                        // noise_sd the scaled table was built for
  std::array<std::int16_t, kTableSize> noise{};  // round(noise_sd * N(0,1)) grey levels
};

ColourScratch& scratch() {
  thread_local ColourScratch s;
  return s;
}

inline std::int16_t to_i16(int v) { return static_cast<std::int16_t>(std::clamp(v, -32768, 32767)); }

// out[k] = clamp(c[k] + n[k], 0, 255) (16-bit saturating sum, then clamped to 8 bit).
inline void add_noise_u8(const std::int16_t* c, const std::int16_t* n, std::size_t len, std::uint8_t* out) {
  std::size_t k = 0;
#if defined(__SSE2__)
  for (; k + 16 <= len; k += 16) {
    const __m128i a0 = _mm_adds_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(c + k)),
                                      _mm_loadu_si128(reinterpret_cast<const __m128i*>(n + k)));
    const __m128i a1 = _mm_adds_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(c + k + 8)),
                                      _mm_loadu_si128(reinterpret_cast<const __m128i*>(n + k + 8)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), _mm_packus_epi16(a0, a1));
  }
#endif
  for (; k < len; ++k) {
    const int v = std::clamp(static_cast<int>(c[k]) + static_cast<int>(n[k]), -32768, 32767);
    out[k] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
  }
}

}  // namespace

void render_colour(const Scene& scene, const Eigen::Isometry3d& world_T_optical, const ColourProfile& p,
                   std::uint64_t noise_seed, hal::ColourImage& out) {
  const hal::Intrinsics K = camera_intrinsics(p.width, p.height, p.hfov_deg);
  const int W = K.width, H = K.height;
  out.intrinsics = K;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  out.bgr.resize(3 * n);

  ColourScratch& s = scratch();
  ImageCaster& caster = s.caster;
  caster.prepare(scene, world_T_optical, K);
  caster.cast_image(s.t, s.slot);

  const Eigen::Vector3d ld = scene.light.direction.normalized();
  const Eigen::Vector3f to_light = (-ld).cast<float>();
  const float ambient = static_cast<float>(scene.light.ambient);
  const float diffuse = static_cast<float>(scene.light.diffuse);
  const double inv_f = 1.0 / K.fx;
  if (s.noise_sd != p.noise_sd) {  // scaled integer noise, rebuilt only when noise_sd changes
    const auto& table = noise_table();
    for (std::size_t k = 0; k < kTableSize; ++k)
      s.noise[k] = static_cast<std::int16_t>(std::lround(p.noise_sd * table[k] / kTableScale));
    s.noise_sd = p.noise_sd;
  }
  const std::int16_t* noise = s.noise.data();
  const std::uint64_t seed = mix(noise_seed ^ 0xC01000ull);

  // Untextured surfaces with a constant normal (floor, box faces) have one colour per
  // slot: a table (primitive << 3 | part, then floor and no-hit) built once per frame
  // holds their rounded colour; every other pixel is shaded on its own.
  const std::size_t n_prim_slots = caster.primitive_count() * 8;
  s.flat.assign(n_prim_slots + 2, FlatColour{});
  auto lut_index = [n_prim_slots](std::uint32_t sl) -> std::size_t {
    return sl < ImageCaster::kFloorSlot ? sl : n_prim_slots + (sl - ImageCaster::kFloorSlot);
  };
  s.flat[n_prim_slots + 1] = FlatColour{0, 0, 0, 1};  // no hit: black (round(0) = 0)
  auto shade_flat = [&](std::uint32_t sl) {
    const Material* m = caster.material(sl);
    const Eigen::Vector3f nrm = caster.normal_world(sl, 0.f, 0.f, 0.f);
    const float shade = ambient + diffuse * std::max(0.f, nrm.dot(to_light));
    const float cb = m->colour.b * shade, cg = m->colour.g * shade, cr = m->colour.r * shade;
    return FlatColour{to_i16(static_cast<int>(cb + 0.5f)), to_i16(static_cast<int>(cg + 0.5f)),
                      to_i16(static_cast<int>(cr + 0.5f)), 1};
  };
  s.flat[n_prim_slots] = shade_flat(ImageCaster::kFloorSlot);
  s.light_local.resize(caster.primitive_count());
  s.box_ndl.resize(n_prim_slots);
  for (std::size_t k = 0; k < caster.primitive_count(); ++k) {
    const std::uint32_t sl0 = static_cast<std::uint32_t>(k) << 3;
    s.light_local[k] = caster.prim(sl0).rotation_f.transpose() * to_light;  // per primitive, not per pixel
    if (caster.kind_of(sl0) != PrimitiveKind::kBox) continue;
    if (caster.textured(sl0)) {
      // hit()'s normal of a box face does not depend on the pixel: the value the
      // per-pixel hit() would give, once per face.
      for (std::uint32_t part = 0; part < 6; ++part)
        s.box_ndl[sl0 | part] = caster.hit(sl0 | part, 0.f, 0.f, 0.f, false, false).normal.cast<float>().dot(to_light);
      continue;
    }
    for (std::uint32_t part = 0; part < 6; ++part) s.flat[sl0 | part] = shade_flat(sl0 | part);
  }
  const FlatColour* flat = s.flat.data();
  s.row.resize(3 * static_cast<std::size_t>(W) + 1);  // + 1: the last flat pixel's 8-byte copy
  std::int16_t* row = s.row.data();

  for (int y = 0; y < H; ++y) {
    const std::size_t row_off = static_cast<std::size_t>(mix(seed + static_cast<std::uint64_t>(y)));
    std::uint8_t* px_row = out.bgr.data() + static_cast<std::size_t>(y) * W * 3;
    const std::uint32_t* srow = s.slot.data() + static_cast<std::size_t>(y) * W;
    const float* trow = s.t.data() + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W;) {
      const std::uint32_t sl = srow[x];
      const FlatColour& fc = flat[lut_index(sl)];
      if (fc.flat) {
        // A run of pixels of this slot: the same 8-byte copy per pixel, the slots
        // compared 4 at a time.
        std::memcpy(row + 3 * x, &fc, sizeof(FlatColour));
        ++x;
#if defined(__SSE2__)
        const __m128i vsl = _mm_set1_epi32(static_cast<int>(sl));
        while (x + 4 <= W &&
               _mm_movemask_epi8(_mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(srow + x)), vsl)) ==
                   0xFFFF) {
          std::int16_t* q = row + 3 * x;
          std::memcpy(q, &fc, sizeof(FlatColour));
          std::memcpy(q + 3, &fc, sizeof(FlatColour));
          std::memcpy(q + 6, &fc, sizeof(FlatColour));
          std::memcpy(q + 9, &fc, sizeof(FlatColour));
          x += 4;
        }
#endif
        while (x < W && srow[x] == sl) {
          std::memcpy(row + 3 * x, &fc, sizeof(FlatColour));
          ++x;
        }
        continue;
      }
#if defined(__SSE2__)
      // Four pixels of one untextured curved surface (ellipsoid, cylinder side, capsule
      // end) in SSE2 lanes: the scalar shading below with the same float operations in
      // the same order (Eigen's 3-term sums are x0 + (x1 + x2)), truncation and int16
      // saturation, so the same bits.
      if (x + 4 <= W && !caster.textured(sl) &&
          _mm_movemask_epi8(_mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(srow + x)),
                                            _mm_set1_epi32(static_cast<int>(sl)))) == 0xFFFF) {
        const ImageCaster::Prim& pr = caster.prim(sl);
        const int part = static_cast<int>(sl & 7u);
        const bool ell = pr.kind == PrimitiveKind::kEllipsoid;
        const bool side = pr.kind == PrimitiveKind::kCylinder && part == kCylSide;
        const bool cap_end = pr.kind == PrimitiveKind::kCylinder && part != kCylSide && pr.capsule;
        if (ell || side || cap_end) {
          const __m128 vx = _mm_setr_ps(static_cast<float>(x), static_cast<float>(x + 1), static_cast<float>(x + 2),
                                        static_cast<float>(x + 3));
          const __m128 vy = _mm_set1_ps(static_cast<float>(y));
          const __m128 t = _mm_loadu_ps(trow + x);
          __m128 q[3];
          for (int k = 0; k < 3; ++k) {
            const __m128 dk = _mm_add_ps(_mm_add_ps(_mm_set1_ps(pr.base[k]), _mm_mul_ps(vx, _mm_set1_ps(pr.ex[k]))),
                                         _mm_mul_ps(vy, _mm_set1_ps(pr.ey[k])));
            q[k] = _mm_add_ps(_mm_set1_ps(pr.o[k]), _mm_mul_ps(t, dk));
          }
          __m128 g0, g1, g2;
          if (ell) {
            g0 = _mm_mul_ps(q[0], _mm_set1_ps(pr.inv_radii.x()));
            g1 = _mm_mul_ps(q[1], _mm_set1_ps(pr.inv_radii.y()));
            g2 = _mm_mul_ps(q[2], _mm_set1_ps(pr.inv_radii.z()));
          } else if (side) {
            g0 = q[0];
            g1 = q[1];
            g2 = _mm_setzero_ps();
          } else {
            g0 = q[0];
            g1 = q[1];
            g2 = _mm_sub_ps(q[2], _mm_set1_ps(part == kCylEndA ? -pr.half.z() : pr.half.z()));
          }
          const Eigen::Vector3f& l_local = s.light_local[sl >> 3];
          const __m128 gn = _mm_sqrt_ps(
              _mm_add_ps(_mm_mul_ps(g0, g0), _mm_add_ps(_mm_mul_ps(g1, g1), _mm_mul_ps(g2, g2))));
          const __m128 dot =
              _mm_add_ps(_mm_mul_ps(g0, _mm_set1_ps(l_local.x())),
                         _mm_add_ps(_mm_mul_ps(g1, _mm_set1_ps(l_local.y())), _mm_mul_ps(g2, _mm_set1_ps(l_local.z()))));
          const __m128 pos = _mm_cmpgt_ps(gn, _mm_setzero_ps());
          const __m128 ndl = _mm_and_ps(pos, _mm_div_ps(dot, gn));
          const __m128 shade =
              _mm_add_ps(_mm_set1_ps(ambient), _mm_mul_ps(_mm_set1_ps(diffuse), _mm_max_ps(ndl, _mm_setzero_ps())));
          const Material* m = pr.material;
          const __m128 half = _mm_set1_ps(0.5f);
          auto chan = [&](float c) {
            return _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(c), shade), half));
          };
          alignas(16) std::int16_t bg[8], rr[8];
          _mm_store_si128(reinterpret_cast<__m128i*>(bg), _mm_packs_epi32(chan(m->colour.b), chan(m->colour.g)));
          const __m128i r4 = chan(m->colour.r);
          _mm_store_si128(reinterpret_cast<__m128i*>(rr), _mm_packs_epi32(r4, r4));
          std::int16_t* q3 = row + 3 * x;
          for (int k = 0; k < 4; ++k) {
            q3[3 * k] = bg[k];
            q3[3 * k + 1] = bg[4 + k];
            q3[3 * k + 2] = rr[k];
          }
          x += 4;
          continue;
        }
      }
#endif
      std::int16_t* pr3 = row + 3 * x;
      float b = 0, g = 0, r = 0;
      {
        {
          const float fx = static_cast<float>(x), fy = static_cast<float>(y);
          const float t = trow[x];
          float ndl;
          const ImageCaster::Prim& pt = caster.prim(sl);
          if (pt.textured) {
            // box faces: the normal is the face's (box_ndl); other surfaces: per pixel
            const bool box = pt.kind == PrimitiveKind::kBox;
            Eigen::Vector3d nrm;
            const SurfaceSample ss = caster.surface(sl, fx, fy, t, t * inv_f, box ? nullptr : &nrm);
            b = ss.b;
            g = ss.g;
            r = ss.r;
            ndl = box ? s.box_ndl[sl] : nrm.cast<float>().dot(to_light);
          } else {
            // Inline normal . light in the primitive's local frame (hot path).
            const ImageCaster::Prim& pr = caster.prim(sl);
            const Material* m = pr.material;
            b = m->colour.b;
            g = m->colour.g;
            r = m->colour.r;
            const Eigen::Vector3f q = pr.o + t * (pr.base + fx * pr.ex + fy * pr.ey);
            const Eigen::Vector3f& l_local = s.light_local[sl >> 3];
            Eigen::Vector3f gr;
            const int part = static_cast<int>(sl & 7u);
            if (pr.kind == PrimitiveKind::kEllipsoid) {
              gr = q.cwiseProduct(pr.inv_radii);
            } else if (pr.kind == PrimitiveKind::kCylinder && part == kCylSide) {
              gr = Eigen::Vector3f(q.x(), q.y(), 0.f);
            } else if (pr.kind == PrimitiveKind::kCylinder && pr.capsule) {
              gr = Eigen::Vector3f(q.x(), q.y(), q.z() - (part == kCylEndA ? -pr.half.z() : pr.half.z()));
            } else if (pr.kind == PrimitiveKind::kCylinder) {
              gr = Eigen::Vector3f(0.f, 0.f, part == kCylEndA ? -1.f : 1.f);
            } else {
              gr = caster.normal_world(sl, fx, fy, t);  // box
              gr = pr.rotation_f.transpose() * gr;
            }
            const float gn = gr.norm();
            ndl = gn > 0.f ? gr.dot(l_local) / gn : 0.f;
          }
          const float shade = ambient + diffuse * std::max(0.f, ndl);
          b *= shade;
          g *= shade;
          r *= shade;
        }
      }
      pr3[0] = to_i16(static_cast<int>(b + 0.5f));
      pr3[1] = to_i16(static_cast<int>(g + 0.5f));
      pr3[2] = to_i16(static_cast<int>(r + 0.5f));
      ++x;
    }
    // Noise: the row reads 3 W consecutive table entries from row_off (mod table size).
    const std::size_t n3 = 3 * static_cast<std::size_t>(W);
    std::size_t i = 0;
    while (i < n3) {
      const std::size_t start = (row_off + i) & (kTableSize - 1);
      const std::size_t len = std::min(n3 - i, kTableSize - start);
      add_noise_u8(row + i, noise + start, len, px_row + i);
      i += len;
    }
  }
}

}  // namespace att::sim
