#pragma once
// /diagnostics as diagnostic_msgs/msg/DiagnosticArray from the command socket's `status`
// (docs/protocol.md), one builder for the ROS 2 sink (ros2.cpp), the Foxglove live view
// (foxglove_sink.cpp) and the MCAP recording (record.cpp): one DiagnosticStatus per device
// role of status.drivers, name "attentiond: <role>", level OK / WARN / ERROR / STALE for
// health ok / degraded / failed / anything else, message "<health>[: <reason>]",
// hardware_id the driver, and every field of status.drivers.<role> as a KeyValue (strings
// as they are, other values as JSON text).
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "drivers/ros2msg/messages.hpp"

namespace att::daemon {

/// Fills out.status from a `status` result ({"drivers": {...}, ...}) or a whole reply
/// ({"ok": true, "result": {...}}); the header is the caller's. false (out.status empty)
/// when it is neither or has no "drivers".
bool diagnostics_from_status(const nlohmann::json& status, ros2msg::DiagnosticArray& out);

/// The same, CDR-encoded with the header stamp `stamp_ns` (ns in the caller's time base)
/// and an empty frame_id: what the Foxglove and MCAP /diagnostics channels carry. An
/// empty array when the status has no drivers.
void encode_diagnostics(const nlohmann::json& status, std::uint64_t stamp_ns, std::vector<std::uint8_t>& out);

}  // namespace att::daemon
