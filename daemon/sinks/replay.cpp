// --replay FILE.mcap: the devices of the config replaced by `driver: mcap` (record.hpp).
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "daemon/settings.hpp"
#include "daemon/sinks/record.hpp"
#include "drivers/registry.hpp"
#include "drivers/replay/mcap_source.hpp"

namespace att::daemon {

void use_replay(Settings& s, const std::string& file) {
  drivers::replay::McapOptions o;
  for (std::size_t i = 0; i < o.topics.size(); ++i) o.topics[i] = s.replay.topics[i];
  drivers::replay::McapSource src(file, o);
  YAML::Node devs(YAML::NodeType::Map);
  int used = 0;
  std::string which;
  for (std::size_t i = 0; i < drivers::kDeviceRoles.size(); ++i) {
    YAML::Node d(YAML::NodeType::Map);
    if (src.has(i)) {
      d["driver"] = "mcap";
      d["file"] = file;
      d["topic"] = o.topics[i];
      d["rate"] = s.replay.rate;
      ++used;
      which += std::string(which.empty() ? "" : ", ") + drivers::kDeviceRoles[i] + " <- " + o.topics[i];
    } else {
      d["driver"] = "none";
    }
    devs[drivers::kDeviceRoles[i]] = d;
  }
  if (used == 0) throw std::runtime_error("--replay " + file + ": none of the replay.topics is in the file");
  s.devices = devs;
  if (s.targets.empty()) {
    const std::string t = src.recorded("targets");
    if (!t.empty()) {
      for (const auto& x : nlohmann::json::parse(t)) {
        const auto& p = x.at("position_m");
        s.targets.push_back({x.at("name").get<std::string>(), Eigen::Vector3d(p.at(0), p.at(1), p.at(2))});
      }
    }
  }
  spdlog::info("replay: {} at {}x: {}; {} targets", file, s.replay.rate, which, s.targets.size());
}

}  // namespace att::daemon
