#pragma once
// The algorithms each stage owns, built from the settings the way the daemon builds
// them (shared by daemon.cpp and the lockstep tool, tools/bench_daemon/lockstep_events.cpp).
// A missing model or database turns that part off with a warning, as in the daemon.
#include <memory>

#include "core/pointing/pointing_pipeline.hpp"
#include "core/showing/showing_pipeline.hpp"
#include "core/verify/verifier.hpp"
#include "daemon/settings.hpp"
#include "daemon/stages/tracker.hpp"

namespace att::daemon {

/// Leg detector (off if its model is missing), torso detector, tracker, laser poses.
TrackerStage::Algorithms tracker_algorithms(const Settings& s);
/// nullptr: pointing gestures off.
std::unique_ptr<core::pointing::PointingPipeline> make_pointing(const Settings& s);
/// nullptr: showing gestures off (database missing or unreadable).
std::unique_ptr<core::showing::ShowingPipeline> make_showing(const Settings& s);
/// nullptr: person verification off.
std::unique_ptr<core::verify::Verifier> make_verifier(const Settings& s);

}  // namespace att::daemon
