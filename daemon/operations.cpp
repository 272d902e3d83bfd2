#include "daemon/operations.hpp"

#include <cmath>

#include "hal/geometry.hpp"

namespace att::daemon {

using nlohmann::json;

namespace {

constexpr double kDefaultLookHeight_m = 1.6;

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

json queue_json(const std::string& name, const std::string& policy, std::size_t depth, const QueueCounters& c) {
  return {{"name", name},         {"policy", policy},       {"depth", depth},      {"pushed", c.pushed},
          {"dropped", c.dropped}, {"skipped", c.skipped}, {"popped", c.popped}};
}

Eigen::Vector3d point3(const json& j, const char* what) {
  if (!j.is_array() || (j.size() != 3 && j.size() != 2))
    throw ApiError("bad_args", std::string(what) + " must be [x, y, z] (m)");
  Eigen::Vector3d p(0, 0, kDefaultLookHeight_m);
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) throw ApiError("bad_args", std::string(what) + " must hold numbers");
    p[static_cast<int>(i)] = j[i].get<double>();
    if (!std::isfinite(p[static_cast<int>(i)])) throw ApiError("bad_args", std::string(what) + " must be finite");
  }
  return p;
}

}  // namespace

Operations::Operations(Edges edges, LiveSettings& live, const SocketParams& params, std::vector<Target> targets,
                       const StatusView& status, hal::Time origin)
    : e_(edges), live_(live), params_(params), targets_(std::move(targets)), view_(status), origin_(origin) {}

std::vector<std::string> Operations::ops() const {
  std::vector<std::string> o{"ping", "status", "persons", "subscribe", "unsubscribe", "look_at", "targets", "get", "set", "rearm"};
  for (const auto& [name, f] : view_.sink_ops) o.push_back(name);
  return o;
}

json Operations::handle(const std::string& op, const json& req) {
  if (op == "status") return op_status();
  if (op == "persons") return op_persons();
  if (op == "look_at") return op_look_at(req);
  if (op == "targets") return op_targets(req);
  if (op == "get") return live_.get(req);
  if (op == "set") return live_.set(req);
  if (op == "rearm") return op_rearm(req);
  if (auto it = view_.sink_ops.find(op); it != view_.sink_ops.end()) return it->second(req);
  std::string known;
  for (const auto& o : ops()) known += (known.empty() ? "" : ", ") + o;
  throw ApiError("unknown_op", "unknown op '" + op + "' (known: " + known + ")");
}

const core::people::Tracks& Operations::tracks() {
  static const core::people::Tracks kNone;
  auto* t = e_.sink.tracks();
  if (!t) return kNone;
  t->update();
  persons_.store(t->read().size(), std::memory_order_relaxed);
  return t->read();
}

std::string Operations::status_line() const {
  int ok = 0, bad = 0;
  if (view_.drivers) {
    for (const auto& d : *view_.drivers) (d.state.load() == 0 ? ok : bad)++;
  }
  return fmt::format("{} drivers ok, {} degraded/failed; {} clients; {} persons", ok, bad,
                     view_.server ? view_.server->stats().clients.load() : 0, persons_.load());
}

json Operations::op_status() {
  const hal::Time now = hal::Clock::now();
  json drivers = json::object();
  for (const auto& d : *view_.drivers) {
    const auto h = d.dev->health();
    const auto c = d.dev->counters();
    const auto state = static_cast<hal::HealthState>(d.state.load());
    // the worse of the driver's own view and the daemon's (stale, read errors)
    const auto worst = std::max(state, h.state);
    const std::int64_t rx = d.last_rx_ns.load();
    drivers[d.role] = {
        {"driver", d.driver},
        {"health", hal::to_string(worst)},
        {"reason", h.reason},
        {"rate_hz", round3(d.rate_hz.load())},
        {"samples", d.samples.load()},
        {"errors", d.errors.load() + c.errors},
        {"timeouts", d.timeouts.load()},
        {"reconnects", c.reconnects},
        {"last_sample_age_s", rx ? json(round3(hal::to_seconds(now - hal::Time(hal::Duration(rx))))) : json(nullptr)},
        {"ended", d.ended.load()},
        // t of the last change of the daemon's view (as the fault events' t), null if none
        {"since_s", d.since_ns.load() ? json(round3(hal::to_seconds(hal::Time(hal::Duration(d.since_ns.load())) - origin_)))
                                      : json(nullptr)},
    };
  }
  json queues = json::array();
  for (const auto& q : view_.queues) queues.push_back(queue_json(q.name, q.policy, q.depth, q.counters()));
  json th = json::object();
  for (const auto& t : *view_.threads) {
    const auto& s = t.stats();
    const auto& sp = t.spec();
    th[std::string(sp.name)] = {
        {"policy", sp.policy == SchedPolicy::kFifo ? "SCHED_FIFO" : "SCHED_OTHER"},
        {"priority", sp.priority},
        {"cpu", sp.cpu},
        {"period_ms", sp.period.count()},
        {"realtime", s.realtime.load()},
        {"loops", s.loops.load()},
        {"last_loop_us", round3(static_cast<double>(s.last_loop_ns.load()) / 1e3)},
        {"max_loop_us", round3(static_cast<double>(s.max_loop_ns.load()) / 1e3)},
        {"overruns", s.overruns.load()},
        {"heartbeat_age_s", round3(hal::to_seconds(now - hal::Time(hal::Duration(s.heartbeat_ns.load()))))},
    };
  }
  json stages = json::object();
  for (const auto& c : view_.stages) stages[c.name] = c.value->load();
  json sinks = json::array();
  for (const auto& s : view_.output->sinks()) {
    json consumes = json::array(), counters = json::object();
    for (std::size_t i = 0; i < kTopicCount; ++i) {
      if (s->consumes().test(i)) consumes.push_back(to_string(static_cast<Topic>(i)));
    }
    for (const auto& c : s->counters())
      counters[to_string(c.topic)] = {{"published", c.published}, {"dropped", c.dropped}, {"missed", c.missed}};
    json entry = {{"name", s->name()}, {"consumes", consumes}, {"topics", counters}};
    if (auto it = view_.sink_state.find(s->name()); it != view_.sink_state.end()) entry["state"] = it->second();
    sinks.push_back(std::move(entry));
  }
  const std::size_t persons = tracks().size();
  const auto& ss = view_.server->stats();
  json joints = nullptr;
  if (auto* j = e_.sink.joints()) {
    j->update();
    const hal::JointStates& js = j->read();
    if (js.header.stamp != hal::Time{}) {
      joints = {{"position_rad", json::array()}, {"velocity_rad_s", json::array()}, {"valid", json::array()},
                {"age_s", round3(hal::to_seconds(now - js.header.stamp))}};
      for (std::size_t i = 0; i < hal::kJointCount; ++i) {
        joints["position_rad"].push_back(round3(js.position_rad[i]));
        joints["velocity_rad_s"].push_back(round3(js.velocity_rad_s[i]));
        joints["valid"].push_back(js.valid[i]);
      }
    }
  }
  return {
      {"version", ATT_VERSION},
      {"uptime_s", round3(hal::to_seconds(now - view_.started_at))},
      {"t_s", round3(hal::to_seconds(now - origin_))},
      {"joints", joints},
      {"mode", view_.mode},
      {"config", view_.config},
      {"scenario", view_.scenario},
      {"realtime",
       {{"mode", view_.realtime == config::RealtimeMode::kEnforce ? "enforce"
                 : view_.realtime == config::RealtimeMode::kWarn  ? "warn"
                                                                  : "off"},
        {"memory_locked", view_.memory_locked}}},
      {"persons", persons},
      {"stages", stages},
      {"drivers", drivers},
      {"queues", queues},
      {"sinks", sinks},
      {"events_published", view_.output->events_published()},
      {"threads", th},
      {"server",
       {{"clients", ss.clients.load()},
        {"connections", ss.connections.load()},
        {"requests", ss.requests.load()},
        {"errors", ss.errors.load()},
        {"events_sent", ss.events_sent.load()},
        {"slow_disconnects", ss.slow_disconnects.load()},
        {"idle_disconnects", ss.idle_disconnects.load()},
        {"refused", ss.refused.load()},
        {"replayed", ss.replayed.load()}}},
  };
}

json Operations::op_persons() {
  const hal::Time now = hal::Clock::now();
  json arr = json::array();
  for (const auto& t : tracks()) {
    arr.push_back({
        {"id", t.id},
        {"state", core::people::to_string(t.state)},
        {"position_m", {round3(t.position_odom_m.x()), round3(t.position_odom_m.y())}},
        {"velocity_m_s", {round3(t.velocity_odom_m_s.x()), round3(t.velocity_odom_m_s.y())}},
        {"position_base_m", {round3(t.position_base_m.x()), round3(t.position_base_m.y())}},
        {"detection_rate", round3(t.detection_rate)},
        {"verifications", t.verifications},
        {"times_viewed", t.times_viewed},
        {"face_height_m", t.face_height_m > 0 ? json(round3(t.face_height_m)) : json(nullptr)},
        {"age_s", round3(hal::to_seconds(now - t.first_seen))},
    });
  }
  return {{"frame", "odom"}, {"persons", arr}};
}

json Operations::op_look_at(const json& req) {
  LookAt la;
  la.duration_s = params_.look_at_duration_s.load();
  if (req.contains("duration_s")) {
    if (!req["duration_s"].is_number() || req["duration_s"].get<double>() <= 0 || req["duration_s"].get<double>() > 600)
      throw ApiError("bad_args", "duration_s must be a number in (0, 600]");
    la.duration_s = req["duration_s"].get<double>();
  }
  json result;
  if (req.value("cancel", false)) {
    la.kind = LookAt::Kind::kCancel;
    result = {{"cancelled", true}};
  } else if (req.contains("person")) {
    if (!req["person"].is_number_unsigned()) throw ApiError("bad_args", "person must be a track id (>= 0)");
    la.kind = LookAt::Kind::kPerson;
    la.person = req["person"].get<std::uint32_t>();
    bool found = false;
    for (const auto& t : tracks()) found = found || t.id == la.person;
    if (!found) throw ApiError("not_found", "no person with id " + std::to_string(la.person));
    result = {{"person", la.person}, {"duration_s", la.duration_s}};
  } else if (req.contains("point")) {
    Eigen::Vector3d p = point3(req["point"], "point");
    const std::string frame = req.value("frame", std::string("odom"));
    if (frame == "base") {
      hal::Odometry odom{};
      if (auto* o = e_.sink.odometry()) {
        o->update();
        odom = o->read();
      }
      p = hal::odom_to_base(odom) * p;
    } else if (frame != "odom") {
      throw ApiError("bad_args", "frame must be odom or base");
    }
    la.kind = LookAt::Kind::kPoint;
    la.point[0] = p.x(), la.point[1] = p.y(), la.point[2] = p.z();
    result = {{"point_odom_m", {round3(p.x()), round3(p.y()), round3(p.z())}}, {"duration_s", la.duration_s}};
  } else {
    throw ApiError("bad_args", "look_at needs person: ID, point: [x, y, z] or cancel: true");
  }
  if (!e_.look_at.push(la)) throw ApiError("busy", "gaze command queue full");
  return result;
}

json Operations::op_targets(const json& req) {
  if (req.contains("set")) {
    const json& s = req["set"];
    if (!s.is_array()) throw ApiError("bad_args", "set must be a list of {name, position_m}");
    std::vector<Target> next;
    for (const auto& e : s) {
      if (!e.is_object() || !e.contains("name") || !e["name"].is_string() || e["name"].get<std::string>().empty())
        throw ApiError("bad_args", "each target needs a non-empty string name");
      Target t;
      t.name = e["name"].get<std::string>();
      if (!e.contains("position_m")) throw ApiError("bad_args", "target " + t.name + " needs position_m");
      t.position_m = point3(e["position_m"], "position_m");
      next.push_back(t);
    }
    targets_ = next;
    e_.targets.post(next);
  }
  json arr = json::array();
  for (const auto& t : targets_) {
    arr.push_back({{"name", t.name}, {"position_m", {t.position_m.x(), t.position_m.y(), t.position_m.z()}}});
  }
  return {{"frame", "odom"}, {"targets", arr}};
}

json Operations::op_rearm(const json& req) {
  const std::string dev = req.contains("device") && req["device"].is_string() ? req["device"].get<std::string>() : "joints";
  for (const auto& d : *view_.drivers) {
    if (d.role != dev) continue;
    const int n = d.dev ? d.dev->rearm() : -1;
    if (n < 0) throw ApiError("bad_args", "device '" + dev + "' (driver " + d.driver + ") has nothing to re-arm");
    return {{"device", dev}, {"rearmed", n}};
  }
  throw ApiError("not_found", "no device '" + dev + "'");
}

}  // namespace att::daemon
