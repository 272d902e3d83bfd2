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
#include <cstdint>

#include "drivers/sim/scene.hpp"
#include "drivers/sim/world.hpp"
#include "hal/types.hpp"

namespace att::sim {

/// Fills everything in out except out.header. world_T_laser maps laser-frame points to
/// the world. Buffers are reused (no allocation once sized).
void render_laser_scan(const Scene& scene, const Eigen::Isometry3d& world_T_laser, const LaserProfile& p,
                       std::uint64_t noise_seed, hal::LaserScan& out);

/// Range noise standard deviation at range r: noise_sd_m * min(1, 0.15 + 0.085 r/m)
/// (3.2 mm at 2 m, 1 cm from 10 m for the default 1 cm).
double range_noise_sd(const LaserProfile& p, double range_m);

/// Number of beams of a profile: round(fov / resolution) + 1 (1081 for the UTM-30LX).
std::size_t laser_beam_count(const LaserProfile& p);

}  // namespace att::sim
