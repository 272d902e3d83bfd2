#pragma once
// Planar laser scanner model (Hokuyo UTM-30LX defaults, see LaserProfile in world.hpp).
//
// Geometry: beam i leaves the laser origin at angle angle_min + i * increment about the
// laser's z axis (laser frame x forward, y left, z up). Each beam is intersected
// exactly with the scene's boxes, cylinders/capsules and ellipsoids (and the floor if the
// laser is tilted). For a level laser (its z axis = world z, the usual mount) a 2D broad
// phase keeps only primitives that cut the scan plane and tests each only against the
// beams inside its angular extent, which makes a 1081-beam scan of a furnished room with
// three people take a few tens of microseconds.
//
// Output: range = distance to the first hit + N(0, range_noise_sd(p, r)) (the profile's
// noise_sd_m is the datasheet figure, reached at 10 m; closer, the noise is lower, as on
// a real UTM-30LX); at depth edges half of the far-side beams return a mixed range
// between the two surfaces (veiling effect, see laser.cpp); no hit, hit beyond
// range_max_m or closer than range_min_m -> +inf ("no return"). Intensity (arbitrary
// units, 0..~8000 like the UTM-30LX) = 8000 * reflectivity * (0.2 + 0.8 |cos incidence|)
// / max(1, sqrt(range)). The scan is taken at one instant (no motion within a sweep).
//
// Determinism: noise from Rng(noise_seed) only; pure function, thread-safe.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "drivers/sim/scene.hpp"
#include "drivers/sim/world.hpp"
#include "hal/types.hpp"

namespace att::sim {

/// Fills everything in out except out.header. world_T_laser maps laser-frame points to
/// the world. Buffers are reused (no allocation once sized).
void render_laser_scan(const Scene& scene, const Eigen::Isometry3d& world_T_laser, const LaserProfile& p,
                       std::uint64_t noise_seed, hal::LaserScan& out);

/// A trouser leg as the laser sees it (the low scan plane cuts the shank). Not a
/// cylinder: its cross-section (perpendicular to the knee-hem axis) is an ellipse with
/// semi-axes across_m (along `lateral`, across the body) and deep_m (front to back),
/// scaled along the axis from (1 - flare) at the knee to 1 at the hem, times a radial
/// factor 1 + sum_k amp[k] cos((k + 2) theta + phase[k]) (theta: the ellipse's
/// parameter angle from `lateral`; k + 2 = 2..kTrouserHarmonics + 1, low orders are
/// folds and drape, high orders fabric wrinkles). A level scan plane cuts the (tilted)
/// tube in that cross-section stretched along the swing direction by 1 / cos(tilt).
/// The cut is rendered as a 64-gon (7 mm edges on a 0.45 m circumference), the union
/// with every other primitive is exact (nearest hit per beam). A tilted laser sees a
/// capsule of the mean radius instead (the shape matters for the leg detector only,
/// which needs a level scan).
inline constexpr int kTrouserHarmonics = 16;
struct TrouserLeg {
  Eigen::Vector3d knee_m = Eigen::Vector3d(0, 0, 0.5);  ///< axis top (world)
  Eigen::Vector3d hem_m = Eigen::Vector3d(0, 0, 0.03);  ///< axis bottom (world)
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitY();   ///< across the body, horizontal unit (world)
  double across_m = 0.085, deep_m = 0.065;              ///< semi-axes at the hem
  double flare = 0.0;                                    ///< 1 - (size at the knee / size at the hem)
  std::array<float, kTrouserHarmonics> amp{}, phase{};
  float reflectivity = 0.45f;
};

/// Same as above with trouser legs in addition to the scene's primitives.
void render_laser_scan(const Scene& scene, const std::vector<TrouserLeg>& trousers,
                       const Eigen::Isometry3d& world_T_laser, const LaserProfile& p, std::uint64_t noise_seed,
                       hal::LaserScan& out);

/// The horizontal cut of a trouser leg at height h: `n` vertices (world x, y)
/// counter-clockwise; false if h is outside the tube's height range. (Exposed for tests.)
bool trouser_cut(const TrouserLeg& t, double h, int n, std::vector<Eigen::Vector2d>& out);

/// Range noise standard deviation at range r: noise_sd_m * min(1, 0.15 + 0.085 r/m)
/// (3.2 mm at 2 m, 1 cm from 10 m for the default 1 cm).
double range_noise_sd(const LaserProfile& p, double range_m);

/// Number of beams of a profile: round(fov / resolution) + 1 (1081 for the UTM-30LX).
std::size_t laser_beam_count(const LaserProfile& p);

}  // namespace att::sim
