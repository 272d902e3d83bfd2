#pragma once
// Config binding of the laser person detectors (issue 4). The daemon's section, e.g.
//
//   people:
//     leg_model: config/models/legs.yaml
//     legs:  {segment_jump_m: 0.13, confidence_threshold: 0.5, ...}
//     torso: {min_width_m: 0.25, max_width_m: 0.6, ...}
//
// read(r, PeopleDetectionParams&) takes that section; the other two take the `legs` /
// `torso` maps themselves. Every key is optional; defaults are the structs' defaults.
#include <string>

#include "config/src/reader.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/torso_detector.hpp"

namespace att::config {

struct PeopleDetectionParams {
  std::string leg_model = "config/models/legs.yaml";  ///< relative paths: to the caller's base dir
  core::people::LegDetectorParams legs;
  core::people::TorsoDetectorParams torso;
};

void read(Reader& r, core::people::LegDetectorParams& p);
void read(Reader& r, core::people::TorsoDetectorParams& p);
void read(Reader& r, PeopleDetectionParams& p);

}  // namespace att::config
