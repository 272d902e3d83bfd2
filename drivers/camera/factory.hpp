#pragma once
#include <memory>

#include "config/src/reader.hpp"
#include "hal/device.hpp"

namespace att::drivers::camera {
/// driver: v4l2. Keys: device, width, height, rate_hz, exposure, hfov_deg, fx, fy, cx, cy, reconnect_max_s.
std::unique_ptr<hal::ColourCamera> make_v4l2_colour(config::Reader& params, const std::string& frame_id);
/// driver: replay. Keys: folder, rate_hz, loop, realtime, fx, fy, cx, cy.
std::unique_ptr<hal::ColourCamera> make_replay_colour(config::Reader& params, const std::string& frame_id);
std::unique_ptr<hal::TofCamera> make_replay_tof(config::Reader& params, const std::string& frame_id);
}  // namespace att::drivers::camera
