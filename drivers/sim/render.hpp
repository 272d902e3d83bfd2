#pragma once
// Image renderers of the simulator: ToF (depth + amplitude) and colour camera.
// Both ray-cast a Scene (world frame, metres; see scene.hpp) through a pinhole camera.
//
// Frames: world_T_optical maps points in the camera OPTICAL frame (z forward, x right,
// y down, metres) to the world frame (x, y on the floor, z up).
// Intrinsics are derived from the profile's field of view (principal point at the image
// centre, square pixels only if the FoVs say so): fx = (w/2) / tan(hfov/2),
// fy = (h/2) / tan(vfov/2) (colour: fy = fx), cx = (w-1)/2, cy = (h-1)/2.
//
// Determinism: the output is a pure function of (scene, pose, profile, noise_seed). No
// global RNG state, no threads. The output's buffers are reused (resized only when the
// profile's image size changes). Headers: only out.header is left to the caller
// (stamp, frame_id, seq); intrinsics, images and amplitude_max are written.
// See docs/sim-render.md for the sensor models.
#include <Eigen/Geometry>
#include <cstdint>

#include "drivers/sim/scene.hpp"
#include "drivers/sim/world.hpp"
#include "hal/types.hpp"

namespace att::sim {

/// Renders a ToF frame: depth_m = z in the optical frame (0 = invalid), amplitude
/// (arbitrary units, full scale out.amplitude_max) from reflectivity * cos(incidence) /
/// r^2, modulated by face/object texture brightness; distance- and amplitude-dependent
/// depth noise; mixed pixels at depth edges; invalid pixels where the amplitude is below
/// p.amplitude_min or the range exceeds p.unambiguous_range_m.
void render_tof(const Scene& scene, const Eigen::Isometry3d& world_T_optical, const TofProfile& p,
                std::uint64_t noise_seed, hal::TofFrame& out);

/// Renders an 8-bit BGR colour image with perspective, textures, Lambert shading with
/// scene.light and small seeded pixel noise (p.noise_sd grey levels).
void render_colour(const Scene& scene, const Eigen::Isometry3d& world_T_optical, const ColourProfile& p,
                   std::uint64_t noise_seed, hal::ColourImage& out);

}  // namespace att::sim
