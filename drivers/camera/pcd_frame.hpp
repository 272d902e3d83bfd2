#pragma once
// Organised point clouds (PCD files, e.g. a Kinect or ToF recording) as hal::TofFrame:
// depth = z of each point (0 where NaN), amplitude = the point's intensity, or the grey
// value of its RGB, and pinhole intrinsics fitted to the cloud by least squares
// (u = fx x/z + cx, v = fy y/z + cy). PCL is confined to this one translation unit.
#include <string>

#include "hal/types.hpp"

namespace att::drivers::camera {

/// Throws std::runtime_error naming the file on failure (missing, unorganised, no xyz).
void load_pcd_as_tof(const std::string& path, hal::TofFrame& out);

}  // namespace att::drivers::camera
