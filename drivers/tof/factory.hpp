#pragma once
#include <memory>

#include "config/src/reader.hpp"
#include "hal/device.hpp"

namespace att::drivers::tof {
/// driver: openni2. Keys: uri, width, height, rate_hz, amplitude, hfov_deg, reconnect_max_s.
std::unique_ptr<hal::TofCamera> make_openni2_tof(config::Reader& params, const std::string& frame_id);
}  // namespace att::drivers::tof
