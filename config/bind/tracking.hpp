#pragma once
// Config binding of the person tracker (core/tracking, paper III-A). The daemon's
// section, e.g.
//
//   tracking:
//     single_laser: true
//     gate_chi2: 9.21
//     accel_noise_m_s2: 1.5
//
// Every key is optional; defaults are TrackerParams' defaults (docs/tracking.md).
#include "config/src/reader.hpp"
#include "core/tracking/person_tracker.hpp"

namespace att::config {
void read(Reader& r, core::tracking::TrackerParams& p);
}  // namespace att::config
