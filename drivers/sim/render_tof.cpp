// ToF renderer (MESA SR4000-like and modern profiles). Model, per pixel:
//   r          radial distance of the surface point (metres)
//   amplitude  kAmplitudeAt1m * reflectivity * nir(texture) * cos(incidence) / r^2
//              (1.0 = a white Lambertian surface at 1 m, normal incidence; may exceed
//              amplitude_max = 1 closer than 1 m, saturation is not modelled)
//   depth      optical z; Gaussian noise along the ray with radial sd
//              noise_sd_at_1m * r^2 * sqrt(A_ref(r) / A), A_ref(r) = 0.5 / r^2, i.e.
//              growing with r^2 for a reference surface (reflectivity 0.5, normal
//              incidence) and with 1/sqrt(amplitude) for darker or slanted ones.
//   invalid    depth 0 if the (noisy) amplitude < amplitude_min or r > unambiguous
//              range (no phase wrap-around: the SR4000 would fold those points back,
//              we drop them; the amplitude is still reported).
//   mixed      at depth discontinuities (a 4-neighbour hits another primitive more
//              than kJumpM away in depth, or nothing), the pixel footprint is
//              supersampled with 2 x 2 sub-rays, each tested against the primitives
//              hit by the 3 x 3 neighbourhood's centre rays; depth = amplitude-weighted mean of the
//              sub-ray depths, amplitude = mean sub-ray amplitude. All primitives are
//              convex, so jumps only happen between different primitives: a flat wall
//              never gets mixed pixels.
//   textures   on face- or object-textured primitives the texture is sampled from the
//              mip level matching the pixel footprint (like the real sensor's pixel
//              area integrating the scene), so face photos are not aliased.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "drivers/sim/raycast.hpp"
#include "drivers/sim/render.hpp"

namespace att::sim {
namespace {

constexpr float kAmplitudeAt1m = 1.0f;       // reflectivity 1, 1 m, normal incidence
constexpr float kReferenceReflectivity = 0.5f;
constexpr float kJumpM = 0.03f;              // depth step that marks a jump edge
constexpr float kMaxNoiseFactor = 10.f;      // cap of sqrt(A_ref / A)
constexpr float kAmplitudeNoiseRel = 0.02f;  // amplitude noise sd, relative
constexpr float kAmplitudeNoiseAbs = 0.001f; // amplitude noise sd, absolute
constexpr int kEdgeSub = 2;                  // edge supersampling: kEdgeSub^2 sub-rays

constexpr std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Immutable table of standard normal samples, built once from a fixed seed (not RNG
// state: a frame's noise is selected from it by noise_seed and the row only).
constexpr std::size_t kTableSize = 1u << 16;
const std::array<float, kTableSize>& normal_table() {
  static const std::array<float, kTableSize> table = [] {
    std::array<float, kTableSize> t{};
    std::uint64_t s = 0x5EEDu;
    for (std::size_t i = 0; i < kTableSize; i += 2) {
      s = mix(s);
      const double u1 = (static_cast<double>(s >> 11) + 1.0) * 0x1.0p-53;
      s = mix(s);
      const double u2 = static_cast<double>(s >> 11) * 0x1.0p-53;
      const double r = std::sqrt(-2.0 * std::log(u1));
      t[i] = static_cast<float>(r * std::cos(6.283185307179586 * u2));
      t[i + 1] = static_cast<float>(r * std::sin(6.283185307179586 * u2));
    }
    return t;
  }();
  return table;
}

struct TofScratch {
  ImageCaster caster;
  std::vector<float> t;           // centre-ray depth (optical z), +inf = none
  std::vector<std::uint32_t> slot;
  std::vector<float> inv_norm;    // 1 / |(x', y', 1)| per pixel
  std::vector<float> amp_row, depth_row;  // noiseless amplitude and depth of one row
  hal::Intrinsics K;
};

TofScratch& scratch() {
  thread_local TofScratch s;
  return s;
}

}  // namespace

void render_tof(const Scene& scene, const Eigen::Isometry3d& world_T_optical, const TofProfile& p,
                std::uint64_t noise_seed, hal::TofFrame& out) {
  const hal::Intrinsics K = camera_intrinsics(p.width, p.height, p.hfov_deg, p.vfov_deg);
  const int W = K.width, H = K.height;
  out.intrinsics = K;
  out.amplitude_max = kAmplitudeAt1m;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  out.depth_m.resize(n);
  out.amplitude.resize(n);

  TofScratch& s = scratch();
  ImageCaster& caster = s.caster;
  caster.prepare(scene, world_T_optical, K);
  const PixelRays& rays = caster.rays();
  if (s.inv_norm.size() != n || s.K.fx != K.fx || s.K.fy != K.fy || s.K.width != W || s.K.height != H) {
    s.inv_norm.resize(n);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        s.inv_norm[static_cast<std::size_t>(y) * W + x] = static_cast<float>(1.0 / rays.length(x, y));
    s.K = K;
  }
  caster.cast_image(s.t, s.slot);
  s.amp_row.resize(static_cast<std::size_t>(W));
  s.depth_row.resize(static_cast<std::size_t>(W));

  const float inf = std::numeric_limits<float>::infinity();

  // Amplitude of the ray through (x, y) that hit `slot` at depth t (range r).
  const double footprint_per_m = 1.0 / std::min(K.fx, K.fy);  // pixel footprint / depth
  auto amplitude_of = [&](std::uint32_t slot, float x, float y, float t, float r) -> float {
    const Material* m = caster.material(slot);
    if (m == nullptr || !(r > 0.f)) return 0.f;
    const float cosi = std::max(0.f, caster.cos_incidence(slot, x, y, t));
    float nir = 1.f;
    if (caster.textured(slot)) nir = caster.surface(slot, x, y, t, t * footprint_per_m).nir;
    return kAmplitudeAt1m * m->reflectivity * nir * cosi / (r * r);
  };
  auto range_of = [&](float x, float y, float t) { return t * rays.length_f(x, y); };

  const auto& table = normal_table();
  const float range_max = static_cast<float>(p.unambiguous_range_m);
  const float amp_min = static_cast<float>(p.amplitude_min);
  const float sd1 = static_cast<float>(p.noise_sd_at_1m_m);
  const std::uint64_t seed = mix(noise_seed ^ 0x70F0F0F0ull);

  for (int y = 0; y < H; ++y) {
    const std::size_t row_off = static_cast<std::size_t>(mix(seed + static_cast<std::uint64_t>(y)));
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      const std::uint32_t sl = s.slot[i];
      const float t = s.t[i];
      const float fx = static_cast<float>(x), fy = static_cast<float>(y);

      // Jump edge? (compare with the 4-neighbours' centre rays)
      bool edge = false;
      const std::uint32_t prim = ImageCaster::primitive_of(sl);
      auto check = [&](std::size_t j) {
        const std::uint32_t sj = s.slot[j];
        if (ImageCaster::primitive_of(sj) == prim) return;
        const float tj = s.t[j];
        if (sj == ImageCaster::kNoHit || sl == ImageCaster::kNoHit || std::abs(tj - t) > kJumpM) edge = true;
      };
      if (x > 0) check(i - 1);
      if (x + 1 < W) check(i + 1);
      if (y > 0) check(i - static_cast<std::size_t>(W));
      if (y + 1 < H) check(i + static_cast<std::size_t>(W));

      float depth = 0.f, amp = 0.f;
      if (edge) {
        // Candidates: the primitives the 3 x 3 neighbourhood's centre rays hit (a pixel's
        // footprint lies between those centres), plus the floor.
        std::uint32_t cand[10];
        int n_cand = 0;
        for (int ny = std::max(0, y - 1); ny <= std::min(H - 1, y + 1); ++ny)
          for (int nx = std::max(0, x - 1); nx <= std::min(W - 1, x + 1); ++nx) {
            const std::uint32_t sj = s.slot[static_cast<std::size_t>(ny) * W + nx];
            if (sj == ImageCaster::kNoHit) continue;
            bool dup = false;
            for (int c = 0; c < n_cand; ++c) dup = dup || ImageCaster::primitive_of(cand[c]) == ImageCaster::primitive_of(sj);
            if (!dup) cand[n_cand++] = sj;
          }
        // Sub-rays: per candidate, count, depth sum and mean position; the amplitude
        // varies little within a pixel, so it is evaluated once per candidate.
        int hits[10] = {};
        float tsum[10] = {}, xsum[10] = {}, ysum[10] = {};
        for (int jy = 0; jy < kEdgeSub; ++jy)
          for (int jx = 0; jx < kEdgeSub; ++jx) {
            const float sx = fx + (static_cast<float>(jx) + 0.5f) / kEdgeSub - 0.5f;
            const float sy = fy + (static_cast<float>(jy) + 0.5f) / kEdgeSub - 0.5f;
            float ts = inf;
            int best = -1;
            for (int c = 0; c < n_cand; ++c) {
              float tc;
              if (caster.cast_slot(cand[c], sx, sy, tc) != ImageCaster::kNoHit && tc < ts) {
                ts = tc;
                best = c;
              }
            }
            if (best < 0) continue;
            ++hits[best];
            tsum[best] += ts;
            xsum[best] += sx;
            ysum[best] += sy;
          }
        float wsum = 0.f, dsum = 0.f;
        for (int c = 0; c < n_cand; ++c) {
          if (hits[c] == 0) continue;
          const float inv = 1.f / static_cast<float>(hits[c]);
          const float mx = xsum[c] * inv, my = ysum[c] * inv, mt = tsum[c] * inv;
          float tc;
          const std::uint32_t sc = caster.cast_slot(cand[c], mx, my, tc);  // exact part at the mean point
          const std::uint32_t use = sc != ImageCaster::kNoHit ? sc : cand[c];
          const float a = amplitude_of(use, mx, my, mt, range_of(mx, my, mt)) * static_cast<float>(hits[c]);
          wsum += a;
          dsum += a * mt;
        }
        amp = wsum / static_cast<float>(kEdgeSub * kEdgeSub);
        depth = wsum > 0.f ? dsum / wsum : 0.f;
      } else if (sl != ImageCaster::kNoHit && t < inf) {
        amp = amplitude_of(sl, fx, fy, t, t / s.inv_norm[i]);
        depth = t;
      }

      s.amp_row[static_cast<std::size_t>(x)] = amp;
      s.depth_row[static_cast<std::size_t>(x)] = depth;
    }
    // Noise and validity of the row (table lookups selected by seed and row): 4 pixels
    // per step in SSE2 with exactly the scalar operations below (std::max/min as the
    // same-condition max/min instructions), then the scalar loop for the rest.
    int x = 0;
#if defined(__SSE2__)
    {
      const __m128 vzero = _mm_setzero_ps(), vrel = _mm_set1_ps(kAmplitudeNoiseRel),
                   vabs = _mm_set1_ps(kAmplitudeNoiseAbs), vamin = _mm_set1_ps(amp_min),
                   vrmax = _mm_set1_ps(range_max), vref = _mm_set1_ps(kAmplitudeAt1m * kReferenceReflectivity),
                   vmaxf = _mm_set1_ps(kMaxNoiseFactor), vtiny = _mm_set1_ps(1e-9f), vsd1 = _mm_set1_ps(sd1);
      for (; x + 4 <= W; x += 4) {
        const std::size_t i = static_cast<std::size_t>(y) * W + x;
        const std::size_t k0 = (row_off + 2 * static_cast<std::size_t>(x)) & (kTableSize - 1);
        __m128 n1, n2;
        if (k0 + 8 <= kTableSize) {
          const __m128 v0 = _mm_loadu_ps(table.data() + k0), v1 = _mm_loadu_ps(table.data() + k0 + 4);
          n1 = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(2, 0, 2, 0));
          n2 = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(3, 1, 3, 1));
        } else {
          auto at = [&](std::size_t j) { return table[(k0 + j) & (kTableSize - 1)]; };
          n1 = _mm_setr_ps(at(0), at(2), at(4), at(6));
          n2 = _mm_setr_ps(at(1), at(3), at(5), at(7));
        }
        const __m128 amp = _mm_loadu_ps(s.amp_row.data() + x), depth = _mm_loadu_ps(s.depth_row.data() + x);
        // amp > 0 ? max(0, amp + n2 (rel amp + abs)) : 0
        const __m128 an = _mm_max_ps(_mm_add_ps(amp, _mm_mul_ps(n2, _mm_add_ps(_mm_mul_ps(vrel, amp), vabs))), vzero);
        const __m128 a_noisy = _mm_and_ps(_mm_cmpgt_ps(amp, vzero), an);
        _mm_storeu_ps(out.amplitude.data() + i, a_noisy);
        const __m128 inv_norm = _mm_loadu_ps(s.inv_norm.data() + i);
        const __m128 r = _mm_div_ps(depth, inv_norm);
        // valid: !(depth <= 0 || a_noisy < amp_min) && !(r > range_max)
        const __m128 valid = _mm_andnot_ps(
            _mm_or_ps(_mm_or_ps(_mm_cmple_ps(depth, vzero), _mm_cmplt_ps(a_noisy, vamin)), _mm_cmpgt_ps(r, vrmax)),
            _mm_castsi128_ps(_mm_set1_epi32(-1)));
        const __m128 rr = _mm_mul_ps(r, r);
        const __m128 a_ref = _mm_div_ps(vref, rr);
        const __m128 factor = _mm_min_ps(_mm_sqrt_ps(_mm_div_ps(a_ref, _mm_max_ps(vtiny, amp))), vmaxf);
        const __m128 sd_r = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(vsd1, r), r), factor);
        const __m128 z = _mm_add_ps(depth, _mm_mul_ps(_mm_mul_ps(n1, sd_r), inv_norm));
        _mm_storeu_ps(out.depth_m.data() + i, _mm_and_ps(valid, _mm_and_ps(_mm_cmpgt_ps(z, vzero), z)));
      }
    }
#endif
    for (; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      const float amp = s.amp_row[static_cast<std::size_t>(x)], depth = s.depth_row[static_cast<std::size_t>(x)];
      const float n1 = table[(row_off + 2 * static_cast<std::size_t>(x)) & (kTableSize - 1)];
      const float n2 = table[(row_off + 2 * static_cast<std::size_t>(x) + 1) & (kTableSize - 1)];
      float a_noisy = amp > 0.f ? std::max(0.f, amp + n2 * (kAmplitudeNoiseRel * amp + kAmplitudeNoiseAbs)) : 0.f;
      out.amplitude[i] = a_noisy;
      if (depth <= 0.f || a_noisy < amp_min) {
        out.depth_m[i] = 0.f;
        continue;
      }
      const float inv_norm = s.inv_norm[i];
      const float r = depth / inv_norm;
      if (r > range_max) {
        out.depth_m[i] = 0.f;
        continue;
      }
      const float a_ref = kAmplitudeAt1m * kReferenceReflectivity / (r * r);
      const float factor = std::min(kMaxNoiseFactor, std::sqrt(a_ref / std::max(amp, 1e-9f)));
      const float sd_r = sd1 * r * r * factor;
      const float z = depth + n1 * sd_r * inv_norm;
      out.depth_m[i] = z > 0.f ? z : 0.f;
    }
  }
}

}  // namespace att::sim
