#include "daemon/sinks/diagnostics.hpp"

#include <string>

namespace att::daemon {

bool diagnostics_from_status(const nlohmann::json& status, ros2msg::DiagnosticArray& out) {
  out.status.clear();
  const nlohmann::json* r = &status;
  if (status.is_object() && status.contains("result") && !status.contains("drivers")) {
    if (!status.value("ok", false)) return false;
    r = &status["result"];
  }
  if (!r->is_object() || !r->contains("drivers") || !(*r)["drivers"].is_object()) return false;
  for (const auto& [role, d] : (*r)["drivers"].items()) {
    if (!d.is_object()) continue;
    const std::string health = d.value("health", "unknown");
    const std::string reason = d.contains("reason") && d["reason"].is_string() ? d["reason"].get<std::string>() : "";
    ros2msg::DiagnosticStatus s;
    s.level = health == "ok"         ? ros2msg::DiagnosticStatus::OK
              : health == "failed"   ? ros2msg::DiagnosticStatus::ERROR
              : health == "degraded" ? ros2msg::DiagnosticStatus::WARN
                                     : ros2msg::DiagnosticStatus::STALE;
    s.name = "attentiond: " + role;
    s.message = health + (reason.empty() ? "" : ": " + reason);
    s.hardware_id = d.contains("driver") && d["driver"].is_string() ? d["driver"].get<std::string>() : "";
    for (const auto& [k, v] : d.items()) s.values.push_back({k, v.is_string() ? v.get<std::string>() : v.dump()});
    out.status.push_back(std::move(s));
  }
  return true;
}

void encode_diagnostics(const nlohmann::json& status, std::uint64_t stamp_ns, std::vector<std::uint8_t>& out) {
  ros2msg::DiagnosticArray a;
  diagnostics_from_status(status, a);
  a.header.stamp.sec = static_cast<std::int32_t>(stamp_ns / 1000000000u);
  a.header.stamp.nanosec = static_cast<std::uint32_t>(stamp_ns % 1000000000u);
  ros2msg::encode(a, out);
}

}  // namespace att::daemon
