#pragma once
// Config binding of the visual verifier (core/verify, paper III-B). Section e.g.
//
//   verify:
//     frontal_cascade: /usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml
//     upper_body_detector: haar
//     face_ratio_min: 0.5
//
// Every key is optional; defaults are VerifierParams' defaults (docs/tracking.md).
#include "config/src/reader.hpp"
#include "core/verify/verifier.hpp"

namespace att::config {
void read(Reader& r, core::verify::VerifierParams& p);
}  // namespace att::config
