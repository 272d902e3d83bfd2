#include "daemon/sinks/foxglove_feed.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "drivers/ros2msg/convert.hpp"

namespace att::daemon::foxglove {

void LatencyRing::add(float v) {
  if (ms.size() < 4096) ms.push_back(v);
  else ms[next] = v;
  next = (next + 1) % 4096;
  ++n;
}

nlohmann::json LatencyRing::summary() const {
  if (ms.empty()) return {{"n", 0}};
  std::vector<float> s = ms;
  std::sort(s.begin(), s.end());
  auto q = [&](double p) { return s[std::min(s.size() - 1, static_cast<std::size_t>(p * static_cast<double>(s.size())))]; };
  return {{"n", n}, {"p50_ms", q(0.5)}, {"p99_ms", q(0.99)}, {"max_ms", s.back()}};
}

void Feed::attach(SinkPort& port, hal::Time origin) {
  port_ = &port;
  origin_ = origin;
  SceneParams sp;
  sp.origin = origin;
  sp.epoch_ns = fake_ ? 0 : wall_epoch_ns(origin);
  scene_ = std::make_unique<SceneBuilder>(geometry_, sp);
}

std::uint64_t Feed::log_ns(hal::Time t) const {
  const auto s = scene_->stamp(t);
  return s.sec < 0 ? 0 : static_cast<std::uint64_t>(s.sec) * 1000000000ull + s.nanosec;
}

std::int64_t Feed::log_time_zero_steady_ns() const {
  return origin_.time_since_epoch().count() - scene_->params().epoch_ns;
}

void Feed::upstream(Ch c, hal::Time stamp, hal::Time published) {
  upstream_[static_cast<std::size_t>(c)].add(static_cast<float>(1e3 * hal::to_seconds(published - stamp)));
}

nlohmann::json Feed::upstream() const {
  nlohmann::json up = nlohmann::json::object();
  for (const auto& c : channels()) {
    const auto& u = upstream_[static_cast<std::size_t>(c.id)];
    if (u.n) up[c.topic] = u.summary();
  }
  return up;
}

void Feed::on_bell(const Wanted& wanted, const Publish& publish) {
  const hal::Time now = hal::Clock::now();
  port_->drain_events([&](const Event& e) {
    if (wanted(Ch::kEvents)) send(publish, Ch::kEvents, scene_->log(e), e.stamp, false);
    const auto markers = scene_->on_event(e);
    if (!markers.markers.empty() && wanted(Ch::kGestures)) send(publish, Ch::kGestures, markers, e.stamp, false);
  });
  const SceneFrames& f = scene_->params().frames;
  for (Topic t : {Topic::kScanLow, Topic::kScanHigh}) {
    auto* q = port_->scans(t);
    const Ch c = t == Topic::kScanLow ? Ch::kScanLow : Ch::kScanHigh;
    while (hal::LaserScan* s = q->pop()) {
      upstream(c, s->header.stamp, q->published_at());
      if (wanted(c)) {
        ros2msg::LaserScan m;
        ros2msg::to_ros(*s, m, t == Topic::kScanLow ? f.laser_low : f.laser_high);
        m.header.stamp = scene_->stamp(s->header.stamp);
        send(publish, c, m, s->header.stamp, true);
      }
      q->release();
    }
  }
  if (auto* q = port_->tof()) {
    while (hal::TofFrame* s = q->pop()) {
      upstream(Ch::kCloud, s->header.stamp, q->published_at());
      if (now >= next_cloud_ && wanted(Ch::kCloud)) {
        next_cloud_ = now + hal::from_seconds(1.0 / p_.cloud_rate_hz);
        ros2msg::PointCloud2 m;
        ros2msg::to_ros(*s, m, f.tof);
        m.header.stamp = scene_->stamp(s->header.stamp);
        send(publish, Ch::kCloud, m, s->header.stamp, true);
      }
      q->release();
    }
  }
  if (auto* q = port_->colour()) {
    while (hal::ColourImage* s = q->pop()) {
      upstream(Ch::kImage, s->header.stamp, q->published_at());
      if (now >= next_image_ && wanted(Ch::kImage)) {
        next_image_ = now + hal::from_seconds(1.0 / p_.image_rate_hz);
        ros2msg::CompressedImage m;
        try {
          ros2msg::to_ros(*s, m, p_.jpeg_quality, f.colour);
          m.header.stamp = scene_->stamp(s->header.stamp);
          send(publish, Ch::kImage, m, s->header.stamp, true);
        } catch (const std::exception& e) {
          if (encode_errors_++ == 0) spdlog::warn("foxglove: colour image not sent: {}", e.what());
        }
      }
      q->release();
    }
  }
}

void Feed::tick(hal::Time now, const Wanted& wanted, const Publish& publish) {
  auto* tracks = port_->tracks();
  auto* odom = port_->odometry();
  auto* joints = port_->joints();
  if (tracks->update()) tracks_dirty_ = true;
  const bool od = odom->update(), jd = joints->update();
  if (od || jd) tf_dirty_ = true;
  if (tracks_dirty_ && now >= next_markers_) {
    tracks_dirty_ = false;
    next_markers_ = now + hal::from_seconds(1.0 / p_.markers_rate_hz);
    const auto& tr = tracks->read();
    const hal::Time st = tr.empty() ? now : tr.front().stamp;
    auto m = scene_->persons(tr, st);  // always: a gone track's DELETE must not be lost
    if (!m.markers.empty() && wanted(Ch::kPersons)) send(publish, Ch::kPersons, m, st, false);
  }
  if (tf_dirty_ && now >= next_tf_) {
    tf_dirty_ = false;
    next_tf_ = now + hal::from_seconds(1.0 / p_.tf_rate_hz);
    const hal::Odometry& o = odom->read();
    const hal::JointStates& js = joints->read();
    const hal::Time st = std::max(o.header.stamp, js.header.stamp);
    if (wanted(Ch::kTf))
      send(publish, Ch::kTf, scene_->tf(o.header.stamp != hal::Time{} ? &o : nullptr,
                                    js.header.stamp != hal::Time{} ? &js : nullptr, tracks->read(), st), st, false);
    if (wanted(Ch::kJoints) && js.header.stamp != hal::Time{}) {
      ros2msg::JointState m;
      ros2msg::to_ros(js, m, "");
      m.header.stamp = scene_->stamp(js.header.stamp);
      send(publish, Ch::kJoints, m, js.header.stamp, false);
    }
    if (wanted(Ch::kOdom) && o.header.stamp != hal::Time{}) {
      ros2msg::Odometry m;
      ros2msg::to_ros(o, m, ros2msg::OdomFrames{scene_->params().frames.odom, scene_->params().frames.base});
      m.header.stamp = scene_->stamp(o.header.stamp);
      send(publish, Ch::kOdom, m, o.header.stamp, false);
    }
  }
  const auto expired = scene_->expire(now);
  if (!expired.markers.empty() && wanted(Ch::kGestures)) send(publish, Ch::kGestures, expired, now, false);
}

using json = nlohmann::json;

namespace {
std::string error_of(const json& r) {
  return r.contains("error") && r["error"].is_object() ? r["error"].value("message", std::string("failed")) : "failed";
}
}  // namespace

void ClientOps::get_parameters(std::vector<std::string> names, json id, Send send) {
  const bool ok = request_(R"({"op":"get"})", [send, names = std::move(names), id](json r) {
    if (!r.value("ok", false)) return send(status_msg(2, "attentiond: get: " + error_of(r)));
    json out{{"op", "parameterValues"}, {"parameters", parameters_from_get(r["result"], names)}};
    if (!id.is_null()) out["id"] = id;
    send(out);
  });
  if (!ok) send(status_msg(2, "attentiond: busy, try again"));
}

void ClientOps::set_parameters(const json& params, json id, Send send, std::function<void(const json&)> updated) {
  if (!params.is_array()) return send(status_msg(2, "attentiond: setParameters: parameters must be a list"));
  auto names = std::make_shared<std::vector<std::string>>();
  auto left = std::make_shared<std::size_t>(params.size());
  auto finish = [this, send, names, id, updated] {
    request_(R"({"op":"get"})", [send, names, id, updated](json r) {
      if (!r.value("ok", false)) return;
      if (!id.is_null())
        send(json{{"op", "parameterValues"}, {"parameters", parameters_from_get(r["result"], *names)}, {"id", id}});
      updated(parameters_from_get(r["result"], {}));
    });
  };
  if (params.empty()) return finish();
  for (const auto& p : params) {
    std::string line;
    try {
      line = set_request(p);
    } catch (const std::exception& e) {
      send(status_msg(2, std::string("attentiond: setParameters: ") + e.what()));
      if (--*left == 0) finish();
      continue;
    }
    const std::string name = p["name"].get<std::string>();
    names->push_back(name);
    const bool ok = request_(line, [send, left, finish, name](json r) {
      if (!r.value("ok", false)) send(status_msg(2, "attentiond: set " + name + ": " + error_of(r)));
      if (--*left == 0) finish();
    });
    if (!ok) {
      send(status_msg(2, "attentiond: busy: " + name + " not set"));
      if (--*left == 0) finish();
    }
  }
}

void ClientOps::look_at(const std::string& line, Send send) {
  const bool ok = request_(line, [send](json r) {
    if (r.value("ok", false)) send(status_msg(0, "attentiond: looking at " + r["result"].dump()));
    else send(status_msg(2, "attentiond: look_at: " + error_of(r)));
  });
  if (!ok) send(status_msg(2, "attentiond: busy: look_at not sent"));
}

json ClientOps::changed(const json& values) {
  json out = json::array();
  std::map<std::string, json> before;
  if (last_.is_array())
    for (const auto& p : last_) before[p["name"].get<std::string>()] = p["value"];
  for (const auto& p : values) {
    const auto it = before.find(p["name"].get<std::string>());
    if (it == before.end() || it->second != p["value"]) out.push_back(p);
  }
  const bool first = !last_.is_array();
  last_ = values;
  return first ? json::array() : out;
}

}  // namespace att::daemon::foxglove
