#pragma once
// YAML binding of the showing-gesture parameters (issue 6, paper IV). The reader is the
// map of the `showing:` section:
//   showing:
//     database: config/objects/objects.yml.gz
//     segment:   { max_distance_m: 2.0, ... }
//     track:     { hold_time_s: 0.5, ... }
//     recognise: { min_inliers: 8, ... }
#include <string>

#include "config/src/reader.hpp"
#include "core/showing/params.hpp"

namespace att::config {

/// The pipeline's parameters plus the object database it loads.
struct ShowingConfig {
  core::showing::ShowingParams params;
  std::string database_path = "config/objects/objects.yml.gz";  ///< relative: to the working directory
};

void read(Reader& r, core::showing::SegmentParams& p);
void read(Reader& r, core::showing::TrackParams& p);
void read(Reader& r, core::showing::RecogniseParams& p);
/// Reads the sub-maps segment, track, recognise (finish() is called on each child).
void read(Reader& r, core::showing::ShowingParams& p);
/// Also reads `database`.
void read(Reader& r, ShowingConfig& c);

}  // namespace att::config
