#pragma once
// YAML binding of the CANopen joint bus parameters (drivers/canopen/params.hpp).
// `r` is the map of the canopen section, e.g. actuators.canopen in attentiond.yaml.
#include "config/src/reader.hpp"
#include "drivers/canopen/params.hpp"

namespace att::config {

/// Reads every key of the section (defaults where absent) and calls r.finish().
/// Joint limits are not read here: they come from the robot geometry (apply_geometry).
void read(Reader& r, drivers::canopen::CanopenParams& p);

}  // namespace att::config
