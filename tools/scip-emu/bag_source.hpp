#pragma once
// Serves the LaserScans of a recorded ROS 1 bag through the SCIP emulator: the emulated
// sensor takes the recording's geometry (ARES from the angle increment, AMIN..AMAX the
// beams, AFRT the beam at 0 rad, DMAX the range limit), and scans are played in order,
// looping at the end. Ranges are rounded to millimetres; beams without a return become
// SCIP error code 1 (below DMIN).
#include <memory>
#include <string>
#include <vector>

#include "drivers/hokuyo/scip_emulator.hpp"

namespace att::tools {

struct BagScans {
  drivers::hokuyo::EmulatorModel model;
  std::vector<std::vector<std::uint32_t>> ranges_mm, intensities;
  std::vector<double> stamps_s;
  double angle_min_rad = 0, angle_increment_rad = 0;
};

/// Throws with the file and the reason on failure (missing topic, inconsistent beams).
std::shared_ptr<const BagScans> load_bag_scans(const std::string& bag, const std::string& topic);
drivers::hokuyo::ScanSource bag_scan_source(std::shared_ptr<const BagScans> scans);

}  // namespace att::tools
