#pragma once
// Serves the simulator's low (or high) laser through the SCIP emulator: the scans a
// UTM-30LX would see in a scenario (drivers/sim), played in the emulator's time, looping
// at the scenario's end. Beams without a return become SCIP error code 1 (below DMIN).
#include <memory>
#include <string>

#include "drivers/hokuyo/scip_emulator.hpp"

namespace att::tools {

/// which: 0 = low laser (legs), 1 = high laser (torsos). Throws with the reason on a bad
/// scenario.
drivers::hokuyo::ScanSource sim_scan_source(const std::string& scenario_path, int which);

}  // namespace att::tools
