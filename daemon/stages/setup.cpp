#include "daemon/stages/setup.hpp"

#include <spdlog/spdlog.h>

#include "daemon/paths.hpp"

namespace att::daemon {

TrackerStage::Algorithms tracker_algorithms(const Settings& s) {
  TrackerStage::Algorithms a;
  const std::string leg_model = find_data(s.people.leg_model);
  if (leg_model.empty()) {
    spdlog::warn("legs: model '{}' not found in {}; leg detection off (torso laser only)", s.people.leg_model,
                 fmt::join(data_dirs(), ":"));
  } else {
    try {
      a.legs.emplace(s.people.legs, leg_model);
    } catch (const std::exception& e) {
      spdlog::warn("legs: {}; leg detection off", e.what());
    }
  }
  a.torso = core::people::TorsoDetector(s.people.torso);
  a.tracker = core::tracking::PersonTracker(s.tracker);
  a.base_T_low = s.geometry.laser_low.transform();
  a.base_T_high = s.geometry.laser_high.transform();
  return a;
}

std::unique_ptr<core::pointing::PointingPipeline> make_pointing(const Settings& s) {
  try {
    return std::make_unique<core::pointing::PointingPipeline>(s.pointing, find_data(s.pointing_model),
                                                              core::pointing::default_cascades());
  } catch (const std::exception& e) {
    spdlog::warn("pointing: {}; pointing gestures off", e.what());
    return nullptr;
  }
}

std::unique_ptr<core::showing::ShowingPipeline> make_showing(const Settings& s) {
  const std::string db = find_data(s.showing.database_path);
  if (db.empty()) {
    spdlog::warn("showing: object database '{}' not found; showing gestures off", s.showing.database_path);
    return nullptr;
  }
  try {
    return std::make_unique<core::showing::ShowingPipeline>(s.showing.params, db);
  } catch (const std::exception& e) {
    spdlog::warn("showing: {}; showing gestures off", e.what());
    return nullptr;
  }
}

std::unique_ptr<core::verify::Verifier> make_verifier(const Settings& s) {
  try {
    return std::make_unique<core::verify::Verifier>(s.verify);
  } catch (const std::exception& e) {
    spdlog::warn("verify: {}; person verification off", e.what());
    return nullptr;
  }
}

}  // namespace att::daemon
