#pragma once
// Config binding of the gaze scheduler (core/gaze, paper III-C). Section e.g.
//
//   gaze:
//     weights: {angle: 1.0, communication: 1.0, verification: 0.5, unviewed: 1.5, discount: 1.0}
//     target_verifications: 3
//     dwell_s: 1.0
//
// Every key is optional; defaults are GazeParams' defaults (docs/tracking.md).
#include "config/src/reader.hpp"
#include "core/gaze/gaze_scheduler.hpp"

namespace att::config {
void read(Reader& r, core::gaze::GazeParams& p);
}  // namespace att::config
