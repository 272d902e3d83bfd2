#pragma once
// The Foxglove live view: a foxglove.websocket.v1 server on the "foxglove" thread
// (docs/liveview.md). Built by make_sinks() when `foxglove.enabled` or --foxglove.
#include <memory>

#include "daemon/sinks/foxglove_config.hpp"
#include "daemon/sinks/sink.hpp"
#include "hal/geometry.hpp"

namespace att::daemon {

/// Binds the listening socket in attach() (a port in use fails the daemon's start).
std::unique_ptr<Sink> make_foxglove_sink(const hal::RobotGeometry& geometry, const FoxgloveParams& params, bool fake);

}  // namespace att::daemon
