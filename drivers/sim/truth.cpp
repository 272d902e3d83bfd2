// GroundTruth -> one JSON line (nlohmann_json). Field names are documented in docs/sim.md.
#include <nlohmann/json.hpp>

#include "drivers/sim/world.hpp"

namespace att::sim {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

std::string GroundTruth::to_json() const {
  nlohmann::json j;
  j["t_s"] = hal::to_seconds(stamp);
  const Eigen::Vector3d p = world_to_base.translation();
  const Eigen::Matrix3d R = world_to_base.linear();
  j["robot"] = {{"x_m", p.x()}, {"y_m", p.y()}, {"yaw_rad", std::atan2(R(1, 0), R(0, 0))}};
  nlohmann::json ps = nlohmann::json::array();
  for (const PersonTruth& t : persons) {
    nlohmann::json q;
    q["id"] = t.id;
    q["name"] = t.name;
    q["present"] = t.present;
    if (t.present) {
      q["position_m"] = vec(t.position_m);
      q["velocity_m_s"] = vec(t.velocity_m_s);
      q["yaw_rad"] = t.yaw_rad;
      q["height_m"] = t.height_m;
      q["head_m"] = vec(t.head_m);
      q["eye_m"] = vec(t.eye_m);
      q["shoulder_m"] = vec(t.shoulder_m);
      q["elbow_m"] = vec(t.elbow_m);
      q["hand_m"] = vec(t.hand_m);
      q["fingertip_m"] = vec(t.fingertip_m);
      q["phase"] = to_string(t.phase);
      q["face_towards_robot"] = t.face_towards_robot;
      if (!t.pointed_target.empty()) {
        q["pointed_target"] = t.pointed_target;
        q["pointing_direction"] = vec(t.pointing_direction);
      }
      if (!t.shown_object.empty()) {
        q["shown_object"] = t.shown_object;
        q["shown_object_m"] = vec(t.shown_object_m);
      }
    }
    ps.push_back(std::move(q));
  }
  j["persons"] = std::move(ps);
  return j.dump();
}

}  // namespace att::sim
