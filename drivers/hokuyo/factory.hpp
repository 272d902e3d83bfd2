#pragma once
// Builds a HokuyoLaser from its config section (drivers.<laser>.params). Keys:
//   transport: tcp|serial, host, port, device, baud, intensities, start_step, end_step,
//   cluster, stall_timeout_s, reconnect_max_s, command_timeout_s
#include <memory>

#include "config/src/reader.hpp"
#include "drivers/hokuyo/hokuyo_laser.hpp"

namespace att::drivers::hokuyo {

HokuyoParams read_params(config::Reader& r, const std::string& frame_id);
std::unique_ptr<hal::LaserScanner> make_hokuyo_laser(config::Reader& params, const std::string& frame_id);

}  // namespace att::drivers::hokuyo
