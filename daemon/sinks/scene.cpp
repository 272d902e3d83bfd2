#include "daemon/sinks/scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace att::daemon {

namespace {

ros2msg::Transform to_msg(const Eigen::Isometry3d& t) {
  ros2msg::Transform m;
  m.translation = {t.translation().x(), t.translation().y(), t.translation().z()};
  const Eigen::Quaterniond q(t.linear());
  m.rotation = {q.x(), q.y(), q.z(), q.w()};
  return m;
}

ros2msg::ColorRGBA rgba(float r, float g, float b, float a = 1.f) { return {r, g, b, a}; }

constexpr const char* kPersons = "persons";
constexpr const char* kIds = "person_ids";
constexpr const char* kVelocity = "velocity";
constexpr const char* kRays = "pointing_rays";
constexpr const char* kTargets = "pointing_targets";
constexpr const char* kObjects = "shown_objects";
constexpr const char* kNames = "shown_names";

}  // namespace

std::int64_t wall_epoch_ns(hal::Time at) {
  const auto wall = std::chrono::system_clock::now().time_since_epoch();
  const auto since = hal::Clock::now() - at;
  return std::chrono::duration_cast<std::chrono::nanoseconds>(wall - since).count();
}

SceneBuilder::SceneBuilder(const hal::RobotGeometry& geometry, SceneParams params) : g_(geometry), p_(std::move(params)) {}

ros2msg::Time SceneBuilder::stamp(hal::Time t) const {
  const std::int64_t ns = p_.epoch_ns + std::chrono::duration_cast<std::chrono::nanoseconds>(t - p_.origin).count();
  ros2msg::Time s;
  // floor division so that a stamp before the origin still has nanosec in [0, 1e9)
  std::int64_t sec = ns / 1000000000;
  std::int64_t rem = ns % 1000000000;
  if (rem < 0) rem += 1000000000, --sec;
  s.sec = static_cast<std::int32_t>(sec);
  s.nanosec = static_cast<std::uint32_t>(rem);
  return s;
}

hal::Time SceneBuilder::from_stamp(const ros2msg::Time& s) const {
  const std::int64_t ns = static_cast<std::int64_t>(s.sec) * 1000000000 + s.nanosec - p_.epoch_ns;
  return p_.origin + std::chrono::nanoseconds(ns);
}

ros2msg::TFMessage SceneBuilder::tf(const hal::Odometry* odom, const hal::JointStates* joints,
                                    const core::people::Tracks& tracks, hal::Time t) const {
  ros2msg::TFMessage m;
  const ros2msg::Time st = stamp(t);
  auto add = [&](const std::string& parent, const std::string& child, const Eigen::Isometry3d& x) {
    ros2msg::TransformStamped ts;
    ts.header.stamp = st;
    ts.header.frame_id = parent;
    ts.child_frame_id = child;
    ts.transform = to_msg(x);
    m.transforms.push_back(std::move(ts));
  };
  const SceneFrames& f = p_.frames;
  add(f.odom, f.base, odom ? hal::odom_to_base(*odom) : Eigen::Isometry3d::Identity());
  add(f.base, f.laser_low, g_.laser_low.transform());
  add(f.base, f.laser_high, g_.laser_high.transform());
  std::array<double, hal::kJointCount> q{};
  if (joints) {
    for (std::size_t i = 0; i < hal::kJointCount; ++i) q[i] = joints->valid[i] ? joints->position_rad[i] : 0.0;
  }
  const Eigen::Isometry3d yaw(Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitZ()));
  const Eigen::Isometry3d pan(Eigen::AngleAxisd(q[1], Eigen::Vector3d::UnitZ()));
  const Eigen::Isometry3d tilt(Eigen::AngleAxisd(q[2], Eigen::Vector3d::UnitY()));
  add(f.base, f.torso, g_.torso_yaw.transform() * yaw);
  add(f.torso, f.neck_pan, g_.neck_pan.transform() * pan);
  add(f.neck_pan, f.neck_tilt, g_.neck_tilt.transform() * tilt);
  add(f.neck_tilt, f.colour, g_.colour_camera.transform() * hal::optical_to_body());
  add(f.neck_tilt, f.tof, g_.tof_camera.transform() * hal::optical_to_body());
  for (const auto& tr : tracks) {
    Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
    b.translation() = Eigen::Vector3d(tr.position_odom_m.x(), tr.position_odom_m.y(), 0.0);
    add(f.odom, f.body_prefix + std::to_string(tr.id), b);
  }
  return m;
}

ros2msg::Marker SceneBuilder::base_marker(const std::string& ns, std::int32_t id, std::int32_t type, hal::Time t) const {
  ros2msg::Marker mk;
  mk.header.stamp = stamp(t);
  mk.header.frame_id = p_.frames.odom;
  mk.ns = ns;
  mk.id = id;
  mk.type = type;
  mk.action = ros2msg::Marker::ADD;
  mk.frame_locked = false;
  return mk;
}

ros2msg::Marker SceneBuilder::deletion(const std::string& ns, std::int32_t id, hal::Time t) const {
  ros2msg::Marker mk = base_marker(ns, id, ros2msg::Marker::CUBE, t);
  mk.action = ros2msg::Marker::DELETE;
  return mk;
}

ros2msg::MarkerArray SceneBuilder::persons(const core::people::Tracks& tracks, hal::Time t) {
  ros2msg::MarkerArray out;
  std::set<std::uint32_t> now;
  last_t_ = std::max(last_t_, t);
  const double h = p_.person_height_m;
  for (const auto& tr : tracks) {
    now.insert(tr.id);
    const auto id = static_cast<std::int32_t>(tr.id);
    const bool verified = tr.state == core::people::TrackState::kVerified;
    const ros2msg::ColorRGBA colour = verified ? rgba(0.20f, 0.80f, 0.30f, 0.8f) : rgba(0.55f, 0.60f, 0.75f, 0.6f);
    const double x = tr.position_odom_m.x(), y = tr.position_odom_m.y();

    ros2msg::Marker body = base_marker(kPersons, id, ros2msg::Marker::CYLINDER, t);
    body.pose.position = {x, y, h / 2};
    body.scale = {2 * p_.person_radius_m, 2 * p_.person_radius_m, h};
    body.color = colour;
    out.markers.push_back(std::move(body));

    ros2msg::Marker text = base_marker(kIds, id, ros2msg::Marker::TEXT_VIEW_FACING, t);
    text.pose.position = {x, y, h + 0.25};
    text.scale = {0, 0, 0.25};
    text.color = rgba(1, 1, 1, 1);
    text.text = std::to_string(tr.id) + (verified ? " verified" : " candidate");
    out.markers.push_back(std::move(text));

    ros2msg::Marker vel = base_marker(kVelocity, id, ros2msg::Marker::ARROW, t);
    vel.points = {{x, y, 0.1}, {x + tr.velocity_odom_m_s.x(), y + tr.velocity_odom_m_s.y(), 0.1}};
    vel.scale = {0.05, 0.10, 0.10};  // shaft diameter, head diameter, head length
    vel.color = colour;
    out.markers.push_back(std::move(vel));
  }
  for (std::uint32_t gone : shown_persons_) {
    if (now.count(gone)) continue;
    for (const char* ns : {kPersons, kIds, kVelocity}) out.markers.push_back(deletion(ns, static_cast<std::int32_t>(gone), t));
  }
  shown_persons_ = std::move(now);
  return out;
}

ros2msg::MarkerArray SceneBuilder::on_event(const Event& e) {
  ros2msg::MarkerArray out;
  const hal::Time until = e.stamp + hal::from_seconds(p_.gesture_hold_s);
  last_t_ = std::max(last_t_, e.stamp);
  auto keep = [&](ros2msg::Marker mk) {
    gestures_.push_back({mk.ns, mk.id, until});
    out.markers.push_back(std::move(mk));
  };
  if (e.kind == EventKind::kPointing) {
    const Eigen::Vector3d o(e.ray_origin[0], e.ray_origin[1], e.ray_origin[2]);
    Eigen::Vector3d d(e.ray_dir[0], e.ray_dir[1], e.ray_dir[2]);
    if (d.norm() > 0) d.normalize();
    const bool matched = !e.name.view().empty();
    const Eigen::Vector3d target(e.x_m, e.y_m, e.z_m);
    // the ray reaches the target's foot point on it, or 3 m without a target
    const double len = matched ? std::max(0.3, (target - o).dot(d)) : 3.0;
    const Eigen::Vector3d end = o + len * d;
    const std::int32_t id = next_gesture_id_++;
    ros2msg::Marker ray = base_marker(kRays, id, ros2msg::Marker::ARROW, e.stamp);
    ray.points = {{o.x(), o.y(), o.z()}, {end.x(), end.y(), end.z()}};
    ray.scale = {0.03, 0.08, 0.15};
    ray.color = matched ? rgba(1.0f, 0.55f, 0.0f) : rgba(0.8f, 0.8f, 0.2f, 0.7f);
    keep(std::move(ray));
    if (matched) {
      ros2msg::Marker tg = base_marker(kTargets, id, ros2msg::Marker::SPHERE, e.stamp);
      tg.pose.position = {target.x(), target.y(), target.z()};
      tg.scale = {0.25, 0.25, 0.25};
      tg.color = rgba(1.0f, 0.2f, 0.1f, 0.9f);
      keep(std::move(tg));
    }
  } else if (e.kind == EventKind::kShowing) {
    const std::int32_t id = next_gesture_id_++;
    ros2msg::Marker box = base_marker(kObjects, id, ros2msg::Marker::CUBE, e.stamp);
    box.pose.position = {e.x_m, e.y_m, e.z_m};
    box.scale = {std::max(0.02, e.size_m[0]), std::max(0.02, e.size_m[1]), std::max(0.02, e.size_m[2])};
    box.color = rgba(0.2f, 0.5f, 1.0f, 0.8f);
    keep(std::move(box));
    ros2msg::Marker name = base_marker(kNames, id, ros2msg::Marker::TEXT_VIEW_FACING, e.stamp);
    name.pose.position = {e.x_m, e.y_m, e.z_m + std::max(0.1, e.size_m[2]) + 0.15};
    name.scale = {0, 0, 0.15};
    name.color = rgba(1, 1, 1, 1);
    name.text = std::string(e.name.view());
    keep(std::move(name));
  }
  return out;
}

ros2msg::MarkerArray SceneBuilder::expire(hal::Time now) {
  ros2msg::MarkerArray out;
  last_t_ = std::max(last_t_, now);
  auto it = std::remove_if(gestures_.begin(), gestures_.end(), [&](const Shown& s) {
    if (s.until > now) return false;
    out.markers.push_back(deletion(s.ns, s.id, now));
    return true;
  });
  gestures_.erase(it, gestures_.end());
  return out;
}

ros2msg::MarkerArray SceneBuilder::clear() {
  ros2msg::MarkerArray out;
  const hal::Time t = last_t_;
  for (const auto& s : gestures_) out.markers.push_back(deletion(s.ns, s.id, t));
  for (std::uint32_t id : shown_persons_) {
    for (const char* ns : {kPersons, kIds, kVelocity}) out.markers.push_back(deletion(ns, static_cast<std::int32_t>(id), t));
  }
  gestures_.clear();
  shown_persons_.clear();
  return out;
}

ros2msg::Log SceneBuilder::log(const Event& e) const {
  ros2msg::Log l;
  l.stamp = stamp(e.stamp);
  const bool fault = e.kind == EventKind::kDriverFault || e.kind == EventKind::kClientDropped;
  l.level = fault && e.detail.view() != "end of data" ? ros2msg::Log::WARN : ros2msg::Log::INFO;
  l.name = std::string("attentiond.") + topic(e.kind);
  l.msg = to_line(e, p_.origin);
  l.file = "";
  l.function = to_string(e.kind);
  l.line = 0;
  return l;
}

}  // namespace att::daemon
