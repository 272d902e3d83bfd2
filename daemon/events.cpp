#include "daemon/events.hpp"

#include <cmath>
#include <cstdio>

namespace att::daemon {

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::kPersonAppeared: return "person_appeared";
    case EventKind::kPersonVerified: return "person_verified";
    case EventKind::kPersonLost: return "person_lost";
    case EventKind::kPointing: return "pointing";
    case EventKind::kShowing: return "showing";
    case EventKind::kDriverFault: return "driver_fault";
    case EventKind::kDriverRecovered: return "driver_recovered";
    case EventKind::kScenarioEnd: return "scenario_end";
  }
  return "?";
}

const char* topic(EventKind k) {
  switch (k) {
    case EventKind::kPersonAppeared:
    case EventKind::kPersonVerified:
    case EventKind::kPersonLost: return "persons";
    case EventKind::kPointing: return "pointing";
    case EventKind::kShowing: return "showing";
    case EventKind::kDriverFault:
    case EventKind::kDriverRecovered: return "faults";
    case EventKind::kScenarioEnd: return "lifecycle";
  }
  return "?";
}

static double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

nlohmann::json to_json(const Event& e, hal::Time origin) {
  nlohmann::json j;
  j["event"] = to_string(e.kind);
  j["seq"] = e.seq;
  j["t"] = round3(hal::to_seconds(e.stamp - origin));
  switch (e.kind) {
    case EventKind::kPersonAppeared:
    case EventKind::kPersonVerified:
    case EventKind::kPersonLost:
      j["id"] = e.person_id;
      j["position_m"] = {round3(e.x_m), round3(e.y_m)};
      j["velocity_m_s"] = {round3(e.vx_m_s), round3(e.vy_m_s)};
      break;
    case EventKind::kPointing:
      j["person"] = e.person_id;
      j["target"] = e.name.view().empty() ? nlohmann::json(nullptr) : nlohmann::json(std::string(e.name.view()));
      j["target_position_m"] = {round3(e.x_m), round3(e.y_m), round3(e.z_m)};
      j["distance_m"] = round3(e.distance_m);
      j["angle_deg"] = round3(e.angle_rad * 180.0 / M_PI);
      j["ray_origin_m"] = {round3(e.ray_origin[0]), round3(e.ray_origin[1]), round3(e.ray_origin[2])};
      j["ray_direction"] = {round3(e.ray_dir[0]), round3(e.ray_dir[1]), round3(e.ray_dir[2])};
      break;
    case EventKind::kShowing:
      j["person"] = e.person_id;
      j["object"] = std::string(e.name.view());
      j["score"] = round3(e.score);
      j["position_m"] = {round3(e.x_m), round3(e.y_m), round3(e.z_m)};
      j["size_m"] = {round3(e.size_m[0]), round3(e.size_m[1]), round3(e.size_m[2])};
      j["distance_m"] = round3(e.distance_m);
      break;
    case EventKind::kDriverFault:
    case EventKind::kDriverRecovered:
      j["device"] = std::string(e.name.view());
      j["reason"] = std::string(e.detail.view());
      break;
    case EventKind::kScenarioEnd: j["scenario"] = std::string(e.name.view()); break;
  }
  return j;
}

std::string to_line(const Event& e, hal::Time origin) {
  char buf[512];
  const double t = hal::to_seconds(e.stamp - origin);
  switch (e.kind) {
    case EventKind::kPersonAppeared:
      std::snprintf(buf, sizeof buf, "[%7.2f s] person %u appeared at (%.2f, %.2f) m", t, e.person_id, e.x_m, e.y_m);
      break;
    case EventKind::kPersonVerified:
      std::snprintf(buf, sizeof buf, "[%7.2f s] person %u verified (face/upper body) at (%.2f, %.2f) m", t,
                    e.person_id, e.x_m, e.y_m);
      break;
    case EventKind::kPersonLost:
      std::snprintf(buf, sizeof buf, "[%7.2f s] person %u lost (last at (%.2f, %.2f) m)", t, e.person_id, e.x_m,
                    e.y_m);
      break;
    case EventKind::kPointing:
      std::snprintf(buf, sizeof buf, "[%7.2f s] person %u points at %s (%.2f, %.2f, %.2f) m, ray distance %.2f m, %.1f deg",
                    t, e.person_id, e.name.view().empty() ? "no target" : e.name.buf.data(), e.x_m, e.y_m, e.z_m,
                    e.distance_m, e.angle_rad * 180.0 / M_PI);
      break;
    case EventKind::kShowing:
      std::snprintf(buf, sizeof buf,
                    "[%7.2f s] person %u shows %s (score %.2f) at (%.2f, %.2f, %.2f) m, size %.2f x %.2f x %.2f m", t,
                    e.person_id, e.name.buf.data(), e.score, e.x_m, e.y_m, e.z_m, e.size_m[0], e.size_m[1],
                    e.size_m[2]);
      break;
    case EventKind::kDriverFault:
      std::snprintf(buf, sizeof buf, "[%7.2f s] FAULT %s: %s", t, e.name.buf.data(), e.detail.buf.data());
      break;
    case EventKind::kDriverRecovered:
      std::snprintf(buf, sizeof buf, "[%7.2f s] %s recovered", t, e.name.buf.data());
      break;
    case EventKind::kScenarioEnd:
      std::snprintf(buf, sizeof buf, "[%7.2f s] scenario %s ended", t, e.name.buf.data());
      break;
  }
  return buf;
}

}  // namespace att::daemon
