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
#include <limits>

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

struct ColourScratch {
  ImageCaster caster;
  std::vector<float> t;
  std::vector<std::uint32_t> slot;
  double noise_sd = -1;                        // noise_sd the scaled table was built for
  std::array<std::int16_t, kTableSize> noise{};  // round(noise_sd * N(0,1)) grey levels
};

ColourScratch& scratch() {
  thread_local ColourScratch s;
  return s;
}

inline std::uint8_t to_u8(int v) { return static_cast<std::uint8_t>(std::clamp(v, 0, 255)); }

}  // namespace

void render_colour(const Scene& scene, const Eigen::Isometry3d& world_T_optical, const ColourProfile& p,
                   std::uint64_t noise_seed, hal::ColourImage& out) {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  const int W = std::max(1, p.width), H = std::max(1, p.height);
  hal::Intrinsics K;
  K.width = W;
  K.height = H;
  K.fx = 0.5 * W / std::tan(0.5 * p.hfov_deg * kDegToRad);
  K.fy = K.fx;
  K.cx = 0.5 * (W - 1);
  K.cy = 0.5 * (H - 1);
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

  // Untextured surfaces with a constant normal (floor, box faces) are shaded once per run
  // of equal slots.
  std::uint32_t cached_slot = ImageCaster::kNoHit;
  float cb = 0, cg = 0, cr = 0;

  for (int y = 0; y < H; ++y) {
    const std::size_t row_off = static_cast<std::size_t>(mix(seed + static_cast<std::uint64_t>(y)));
    std::uint8_t* px = out.bgr.data() + static_cast<std::size_t>(y) * W * 3;
    const std::uint32_t* srow = s.slot.data() + static_cast<std::size_t>(y) * W;
    const float* trow = s.t.data() + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W; ++x, px += 3) {
      const std::uint32_t sl = srow[x];
      float b = 0, g = 0, r = 0;
      if (sl != ImageCaster::kNoHit) {
        const bool flat = sl == ImageCaster::kFloorSlot || caster.kind_of(sl) == PrimitiveKind::kBox;
        if (flat && !caster.textured(sl)) {
          if (sl != cached_slot) {
            const Material* m = caster.material(sl);
            const Eigen::Vector3f nrm = caster.normal_world(sl, 0.f, 0.f, 0.f);
            const float shade = ambient + diffuse * std::max(0.f, nrm.dot(to_light));
            cb = m->colour.b * shade;
            cg = m->colour.g * shade;
            cr = m->colour.r * shade;
            cached_slot = sl;
          }
          b = cb;
          g = cg;
          r = cr;
        } else {
          const float fx = static_cast<float>(x), fy = static_cast<float>(y);
          const float t = trow[x];
          float ndl;
          if (caster.textured(sl)) {
            const Hit h = caster.hit(sl, fx, fy, t);
            const SurfaceSample ss = sample_surface(h, t * inv_f);
            b = ss.b;
            g = ss.g;
            r = ss.r;
            ndl = h.normal.cast<float>().dot(to_light);
          } else {
            // Inline normal . light in the primitive's local frame (hot path).
            const ImageCaster::Prim& pr = caster.prim(sl);
            const Material* m = pr.material;
            b = m->colour.b;
            g = m->colour.g;
            r = m->colour.r;
            const Eigen::Vector3f q = pr.o + t * (pr.base + fx * pr.ex + fy * pr.ey);
            const Eigen::Vector3f l_local = pr.rotation_f.transpose() * to_light;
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
      const std::size_t k = row_off + 3 * static_cast<std::size_t>(x);
      px[0] = to_u8(static_cast<int>(b + 0.5f) + noise[k & (kTableSize - 1)]);
      px[1] = to_u8(static_cast<int>(g + 0.5f) + noise[(k + 1) & (kTableSize - 1)]);
      px[2] = to_u8(static_cast<int>(r + 0.5f) + noise[(k + 2) & (kTableSize - 1)]);
    }
  }
}

}  // namespace att::sim
