#include "daemon/live_settings.hpp"

#include <spdlog/spdlog.h>

#include <functional>

#include "daemon/paths.hpp"
#include "daemon/server.hpp"

namespace att::daemon {

using nlohmann::json;

namespace {

YAML::Node find_node(const YAML::Node& root, const std::string& key) {
  YAML::Node n = YAML::Clone(root);
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!n.IsMap() || !n[part]) return YAML::Node();
    n = n[part];
    if (dot == std::string::npos) return n;
    start = dot + 1;
  }
}

json scalar_json(const std::string& s) {
  try {
    return json::parse(s);
  } catch (...) {
    return s;
  }
}

}  // namespace

LiveSettings::LiveSettings(Settings& settings, ParamBoxes& boxes, const Options& opt, std::string config_file)
    : settings_(settings), boxes_(boxes), opt_(opt), config_file_(std::move(config_file)) {
  apply_live(settings_);
}

void LiveSettings::apply_live(const Settings& s) {
  boxes_.socket.look_at_duration_s = s.daemon.look_at_duration_s;
  boxes_.socket.print_events = s.daemon.print_events;
  boxes_.drivers.stale_after_ms = s.daemon.stale_after_ms;
  boxes_.drivers.stale_after_periods = s.daemon.stale_after_periods;
  boxes_.drivers.fault_log_interval_ms = s.daemon.fault_log_interval_ms;
  boxes_.gesture.write({s.pointing.target.max_distance_m});
  boxes_.vision.write({s.verify_rate_hz});
  boxes_.gaze.write(s.gaze);
  if (spdlog::get("attentiond")) spdlog::set_level(spdlog::level::from_str(s.daemon.log_level));
}

/// Applies the live parameters of `fresh` (validated) whose keys changed, and keeps them
/// as the running settings. Caller holds mutex_. Throws (and changes nothing) if the
/// showing stage could not be rebuilt.
void LiveSettings::apply_changed(const Settings& fresh, const std::vector<std::string>& changed) {
  bool showing_changed = false;
  for (const auto& k : changed) showing_changed = showing_changed || (is_live_key(k) && k.rfind("showing.", 0) == 0);
  if (showing_changed && showing_enabled_) {
    // built here (server / main thread: loads the object database), swapped in by the
    // gesture thread between frames; the stage's tracking state starts afresh
    const std::string db = find_data(settings_.showing.database_path);
    auto next = std::make_unique<core::showing::ShowingPipeline>(fresh.showing.params, db);
    boxes_.showing.post(std::move(next));
  }
  apply_live(fresh);
  settings_.daemon.look_at_duration_s = fresh.daemon.look_at_duration_s;
  settings_.daemon.log_level = fresh.daemon.log_level;
  settings_.daemon.print_events = fresh.daemon.print_events;
  settings_.daemon.stale_after_ms = fresh.daemon.stale_after_ms;
  settings_.daemon.stale_after_periods = fresh.daemon.stale_after_periods;
  settings_.daemon.fault_log_interval_ms = fresh.daemon.fault_log_interval_ms;
  settings_.gaze = fresh.gaze;
  settings_.pointing.target.max_distance_m = fresh.pointing.target.max_distance_m;
  if (showing_changed) settings_.showing.params = fresh.showing.params;
  settings_.verify_rate_hz = fresh.verify_rate_hz;
}

void LiveSettings::reload() {
  try {
    Settings fresh = load_settings(config_file_);
    std::lock_guard<std::mutex> l(mutex_);
    if (!opt_.log_level.empty()) fresh.daemon.log_level = opt_.log_level;
    if (opt_.print_events >= 0) fresh.daemon.print_events = opt_.print_events != 0;
    else if (opt_.fake) fresh.daemon.print_events = true;
    const std::vector<std::string> changed = changed_keys(settings_.doc, fresh.doc);
    std::vector<std::string> applied, restart;
    for (const auto& k : changed) (is_live_key(k) ? applied : restart).push_back(k);
    apply_changed(fresh, changed);
    settings_.doc.reset(fresh.doc);  // reset, not =: yaml-cpp's operator= merges and keeps the old node memory
    for (const auto& k : applied) pending_restart_.erase(k);
    for (const auto& k : restart) pending_restart_.insert(k);
    spdlog::info("reload: {} re-read; {} changed; applied: [{}]; need a restart: [{}]", config_file_, changed.size(),
                 fmt::join(applied, ", "), fmt::join(restart, ", "));
  } catch (const std::exception& e) {
    spdlog::error("reload: {}; keeping the running parameters", e.what());
  }
}

json LiveSettings::value_of(const std::string& key) {
  YAML::Node n = find_node(settings_.doc, key);
  if (n && n.IsScalar()) return scalar_json(n.Scalar());
  // not in the file: the schema default
  config::SchemaLog log;
  read_settings(settings_.doc, settings_.file, &log);
  for (const auto& k : log.keys()) {
    if (k.key == key) return scalar_json(k.default_text);
  }
  throw ApiError("not_found", "no key '" + key + "'");
}

/// get: one key, or (no key) every scalar key of the schema with its value, unit and
/// whether it is live; "live" repeats the live ones as a map {key: value}.
json LiveSettings::get(const json& req) {
  std::lock_guard<std::mutex> l(mutex_);
  if (!req.contains("key")) {
    config::SchemaLog log;
    read_settings(settings_.doc, settings_.file, &log);
    const auto flat = flatten(settings_.doc);
    json keys = json::array(), live_map = json::object();
    for (const auto& k : log.keys()) {
      if (k.type == "map" || k.key.find('[') != std::string::npos || k.key.rfind("devices", 0) == 0) continue;
      auto it = flat.find(k.key);
      const json v = it != flat.end() ? scalar_json(it->second) : scalar_json(k.default_text);
      const bool lv = is_live_key(k.key);
      json e = {{"key", k.key}, {"value", v}, {"live", lv}, {"unit", k.unit}};
      if (pending_restart_.count(k.key)) e["pending_restart"] = true;
      keys.push_back(std::move(e));
      if (lv) live_map[k.key] = v;
    }
    return {{"live", live_map}, {"keys", keys}};
  }
  if (!req["key"].is_string()) throw ApiError("bad_args", "key must be a string");
  const std::string key = req["key"].get<std::string>();
  json r = {{"key", key}, {"value", value_of(key)}, {"live", is_live_key(key)}};
  if (pending_restart_.count(key)) r["pending_restart"] = true;
  return r;
}

json LiveSettings::set(const json& req) {
  if (!req.contains("key") || !req["key"].is_string()) throw ApiError("bad_args", "set needs key: \"section.name\"");
  if (!req.contains("value")) throw ApiError("bad_args", "set needs value");
  const std::string key = req["key"].get<std::string>();
  if (!is_live_key(key)) throw ApiError("not_live", "'" + key + "' cannot change while running (restart needed)");
  const json& v = req["value"];
  if (!v.is_primitive() || v.is_null()) throw ApiError("bad_args", "value must be a number, string or bool");
  std::lock_guard<std::mutex> l(mutex_);
  YAML::Node doc = YAML::Clone(settings_.doc);
  if (!doc || !doc.IsMap()) doc = YAML::Node(YAML::NodeType::Map);
  YAML::Node n = doc;
  std::size_t start = 0;
  std::vector<std::string> parts;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  std::function<void(YAML::Node, std::size_t)> assign = [&](YAML::Node node, std::size_t i) {
    if (i + 1 == parts.size()) {
      node[parts[i]] = v.is_string() ? v.get<std::string>() : v.dump();
      return;
    }
    if (!node[parts[i]] || !node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    assign(node[parts[i]], i + 1);
  };
  assign(n, 0);
  Settings s;
  try {
    s = read_settings(YAML::Load(YAML::Dump(doc)), "set", nullptr);
  } catch (const config::ConfigError& e) {
    throw ApiError("bad_args", e.what());
  }
  if (!opt_.log_level.empty() && key != "daemon.log_level") s.daemon.log_level = settings_.daemon.log_level;
  if (key != "daemon.print_events") s.daemon.print_events = settings_.daemon.print_events;  // --fake / --print-events
  try {
    apply_changed(s, {key});
  } catch (const std::exception& e) {
    throw ApiError("failed", std::string("cannot apply ") + key + ": " + e.what());
  }
  // reset, not =: yaml-cpp's Node::operator= merges the old document's node memory into
  // the new one and never frees it (jbeder/yaml-cpp#232, #944): ~20 kB kept per `set`
  settings_.doc.reset(doc);
  spdlog::info("set {} = {}", key, v.dump());
  return {{"key", key}, {"value", v}};
}

}  // namespace att::daemon
