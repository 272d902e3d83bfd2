// SceneBuilder: the perceived scene as TF, markers and log lines (daemon/sinks/scene.hpp).
#include "daemon/sinks/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace {

using namespace att;
using namespace att::daemon;

hal::Time at(double s) { return hal::Time(hal::from_seconds(100.0 + s)); }

SceneBuilder make() {
  SceneParams p;
  p.origin = at(0);
  p.gesture_hold_s = 2.0;
  return SceneBuilder(hal::RobotGeometry{}, p);
}

core::people::Track track(std::uint32_t id, double x, double y, bool verified = false) {
  core::people::Track t;
  t.id = id;
  t.position_odom_m = {x, y};
  t.velocity_odom_m_s = {0.5, 0};
  t.state = verified ? core::people::TrackState::kVerified : core::people::TrackState::kCandidate;
  return t;
}

Eigen::Isometry3d to_iso(const ros2msg::Transform& t) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  x.linear() = Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z).toRotationMatrix();
  return x;
}

// child -> (parent, transform)
std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> tree(const ros2msg::TFMessage& m) {
  std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> out;
  for (const auto& t : m.transforms) out[t.child_frame_id] = {t.header.frame_id, to_iso(t.transform)};
  return out;
}

Eigen::Isometry3d chain(const std::map<std::string, std::pair<std::string, Eigen::Isometry3d>>& t, std::string from,
                        const std::string& to) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  while (from != to) {
    auto it = t.find(from);
    if (it == t.end()) throw std::runtime_error("no parent of " + from);
    x = it->second.second * x;
    from = it->second.first;
  }
  return x;
}

TEST(Scene, StampsAreSimulatedTimeSinceTheOriginOrWallTime) {
  SceneBuilder s = make();
  const auto st = s.stamp(at(12.25));
  EXPECT_EQ(st.sec, 12);
  EXPECT_EQ(st.nanosec, 250000000u);
  const auto before = s.stamp(at(-0.5));
  EXPECT_EQ(before.sec, -1);
  EXPECT_EQ(before.nanosec, 500000000u);
  EXPECT_EQ(s.from_stamp(st), at(12.25));
  SceneParams p;
  p.origin = hal::Clock::now();
  p.epoch_ns = wall_epoch_ns(p.origin);
  SceneBuilder w(hal::RobotGeometry{}, p);
  EXPECT_GT(w.stamp(p.origin).sec, 1700000000) << "a date after 2023";
}

TEST(Scene, TfChainsGiveTheCameraPosesOfTheGeometry) {
  SceneBuilder s = make();
  hal::Odometry od;
  od.x_m = 1.5;
  od.y_m = -0.5;
  od.yaw_rad = 0.7;
  hal::JointStates js;
  js.position_rad = {0.3, -0.4, 0.2};
  js.valid = {true, true, true};
  const core::people::Tracks tracks{track(4, 2, 1)};
  const auto m = s.tf(&od, &js, tracks, at(3));
  ASSERT_EQ(m.transforms.size(), 9u) << "8 robot frames and one body";
  for (const auto& t : m.transforms) EXPECT_EQ(t.header.stamp.sec, 3);
  const auto t = tree(m);
  const hal::RobotGeometry g;
  const Eigen::Isometry3d tof = chain(t, "tof_optical", "base_link");
  EXPECT_TRUE(tof.isApprox(g.base_to_tof_optical(js.position_rad), 1e-9));
  const Eigen::Isometry3d colour = chain(t, "colour_optical", "base_link");
  EXPECT_TRUE(colour.isApprox(g.base_to_colour_optical(js.position_rad), 1e-9));
  EXPECT_TRUE(chain(t, "base_link", "odom").isApprox(hal::odom_to_base(od), 1e-9));
  EXPECT_TRUE(chain(t, "laser_low", "base_link").isApprox(g.laser_low.transform(), 1e-9));
  const Eigen::Vector3d body = chain(t, "body_4", "odom").translation();
  EXPECT_NEAR(body.x(), 2, 1e-12);
  EXPECT_NEAR(body.y(), 1, 1e-12);
  // without odometry and joints: identity base, joints at zero
  const auto t0 = tree(s.tf(nullptr, nullptr, {}, at(3)));
  EXPECT_TRUE(chain(t0, "tof_optical", "base_link").isApprox(g.base_to_tof_optical({0, 0, 0}), 1e-9));
  EXPECT_TRUE(chain(t0, "base_link", "odom").isApprox(Eigen::Isometry3d::Identity(), 1e-12));
}

TEST(Scene, PersonsAreMarkersAndAGoneTrackIsDeletedOnce) {
  SceneBuilder s = make();
  auto m = s.persons({track(1, 2, 0), track(2, 3, 1, true)}, at(1));
  ASSERT_EQ(m.markers.size(), 6u);
  std::map<std::string, int> ns;
  for (const auto& mk : m.markers) {
    EXPECT_EQ(mk.action, ros2msg::Marker::ADD);
    EXPECT_EQ(mk.header.frame_id, "odom");
    ++ns[mk.ns];
  }
  EXPECT_EQ(ns["persons"], 2);
  EXPECT_EQ(ns["person_ids"], 2);
  EXPECT_EQ(ns["velocity"], 2);
  const auto& cyl = m.markers[3];
  EXPECT_EQ(cyl.type, ros2msg::Marker::CYLINDER);
  EXPECT_EQ(cyl.id, 2);
  EXPECT_DOUBLE_EQ(cyl.pose.position.x, 3);
  EXPECT_NE(m.markers[0].color.g, cyl.color.g) << "candidate and verified differ in colour";
  EXPECT_EQ(m.markers[4].text, "2 verified");

  m = s.persons({track(2, 3.1, 1, true)}, at(2));
  int deletes = 0;
  for (const auto& mk : m.markers) {
    if (mk.action == ros2msg::Marker::DELETE) {
      ++deletes;
      EXPECT_EQ(mk.id, 1);
    }
  }
  EXPECT_EQ(deletes, 3) << "cylinder, text and velocity of track 1";
  m = s.persons({track(2, 3.2, 1, true)}, at(3));
  for (const auto& mk : m.markers) EXPECT_EQ(mk.action, ros2msg::Marker::ADD) << "deleted only once";
  EXPECT_EQ(s.shown(), 3u);
  m = s.clear();
  EXPECT_EQ(m.markers.size(), 3u);
  for (const auto& mk : m.markers) EXPECT_EQ(mk.action, ros2msg::Marker::DELETE);
  EXPECT_EQ(s.shown(), 0u);
}

TEST(Scene, PointingRayReachesItsTargetAndEndsAfterTheHold) {
  SceneBuilder s = make();
  Event e;
  e.kind = EventKind::kPointing;
  e.stamp = at(10);
  e.name.set("picture");
  e.x_m = 0, e.y_m = -3, e.z_m = 1.5;
  e.ray_origin[0] = 0, e.ray_origin[1] = 0, e.ray_origin[2] = 1.5;
  e.ray_dir[0] = 0, e.ray_dir[1] = -1, e.ray_dir[2] = 0;
  auto m = s.on_event(e);
  ASSERT_EQ(m.markers.size(), 2u);
  const auto& ray = m.markers[0];
  EXPECT_EQ(ray.ns, "pointing_rays");
  EXPECT_EQ(ray.type, ros2msg::Marker::ARROW);
  ASSERT_EQ(ray.points.size(), 2u);
  EXPECT_NEAR(ray.points[1].y, -3, 1e-12);
  EXPECT_EQ(m.markers[1].ns, "pointing_targets");
  EXPECT_DOUBLE_EQ(m.markers[1].pose.position.y, -3);
  EXPECT_EQ(s.stamp(e.stamp).sec, ray.header.stamp.sec);
  const auto ray_id = ray.id;  // `ray` refers into `m`, which the next call replaces

  Event none = e;
  none.name.set("");
  none.stamp = at(11);
  m = s.on_event(none);
  ASSERT_EQ(m.markers.size(), 1u) << "no target: the ray alone, 3 m long";
  EXPECT_NEAR(m.markers[0].points[1].y, -3, 1e-12);
  EXPECT_NE(m.markers[0].id, ray_id);

  EXPECT_TRUE(s.expire(at(11.9)).markers.empty());
  m = s.expire(at(12.0));
  ASSERT_EQ(m.markers.size(), 2u) << "the first ray and its target";
  for (const auto& mk : m.markers) {
    EXPECT_EQ(mk.action, ros2msg::Marker::DELETE);
    EXPECT_EQ(mk.id, ray_id);
  }
  m = s.expire(at(13.5));
  ASSERT_EQ(m.markers.size(), 1u);
  EXPECT_TRUE(s.expire(at(20)).markers.empty());
}

TEST(Scene, ShowingIsABoxWithItsNameAndEventsAreLogLines) {
  SceneBuilder s = make();
  Event e;
  e.kind = EventKind::kShowing;
  e.stamp = at(13.5);
  e.name.set("cornflakes");
  e.x_m = 1.65, e.y_m = 0.3, e.z_m = 1.18;
  e.size_m[0] = 0.27, e.size_m[1] = 0.18, e.size_m[2] = 0.07;
  auto m = s.on_event(e);
  ASSERT_EQ(m.markers.size(), 2u);
  EXPECT_EQ(m.markers[0].type, ros2msg::Marker::CUBE);
  EXPECT_DOUBLE_EQ(m.markers[0].scale.x, 0.27);
  EXPECT_EQ(m.markers[1].text, "cornflakes");

  const auto l = s.log(e);
  EXPECT_EQ(l.level, ros2msg::Log::INFO);
  EXPECT_EQ(l.name, "attentiond.showing");
  EXPECT_NE(l.msg.find("shows cornflakes"), std::string::npos) << l.msg;
  EXPECT_EQ(l.stamp.sec, 13);
  Event f;
  f.kind = EventKind::kDriverFault;
  f.stamp = at(1);
  f.name.set("laser_low");
  f.detail.set("no data for 500 ms");
  EXPECT_EQ(s.log(f).level, ros2msg::Log::WARN);
  f.detail.set("end of data");
  EXPECT_EQ(s.log(f).level, ros2msg::Log::INFO);
  Event p;
  p.kind = EventKind::kPersonAppeared;
  EXPECT_TRUE(s.on_event(p).markers.empty());

  // the messages survive the codec (what every sink sends)
  std::vector<std::uint8_t> bytes;
  ros2msg::encode(m, bytes);
  ros2msg::MarkerArray back;
  ros2msg::decode(bytes.data(), bytes.size(), back);
  ASSERT_EQ(back.markers.size(), 2u);
  EXPECT_EQ(back.markers[1].text, "cornflakes");
  ros2msg::TFMessage tf = s.tf(nullptr, nullptr, {}, at(1));
  ros2msg::encode(tf, bytes);
  ros2msg::TFMessage tf2;
  ros2msg::decode(bytes.data(), bytes.size(), tf2);
  EXPECT_EQ(tf2.transforms.size(), tf.transforms.size());
}

}  // namespace
