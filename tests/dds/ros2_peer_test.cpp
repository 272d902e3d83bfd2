// attentiond as a ROS 2 node, seen by an independent peer on Fast DDS (issue 17, Tests):
// the daemon runs on simulated hardware (demo scenario) with the ros2 sink on; the peer
// subscribes with ROS 2's QoS to what it publishes, decodes it with Fast CDR, and checks
// it against the simulator's ground truth: the person where she is, her body frame, the
// pointing gesture at the target she points at, diagnostics for every device and the node
// in ros_discovery_info. Runs in a network namespace with only lo (tests/dds/netns.sh),
// both stacks on their loopback-only profiles (config/dds/).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "daemon/daemon.hpp"
#include "daemon/log.hpp"
#include "daemon/sinks/sink.hpp"
#include "drivers/sim/world.hpp"
#include "tests/dds/fastcdr_decode.hpp"
#include "tests/dds/fastdds_peer.hpp"
#include "tests/dds/only_loopback.hpp"
#include "tests/dds/origin_probe.hpp"
#include "tools/attentionctl/client.hpp"

namespace {

using namespace att;
using namespace att::testing;

TEST(Ros2Peer, FastDdsSeesThePersonHerBodyFrameAndHerPointingGesture) {
  const std::string others = non_loopback_interfaces();
  ASSERT_TRUE(others.empty()) << "network interfaces besides lo: " << others << "-- run through tests/dds/netns.sh";
  daemon::init_logging("warn");
  ::setenv("ROS_DOMAIN_ID", "23", 1);  // the daemon's ros2.domain_id is -1: it must take this one

  FastDdsPeer peer(23, std::string(ATT_SOURCE_ROOT) + "/config/dds/fastdds-loopback.xml");
  const int people = peer.subscribe("rt/people", "people_msgs::msg::dds_::People_", PeerQos::kDefault);
  const int bodies = peer.subscribe("rt/humans/bodies/tracked", "hri_msgs::msg::dds_::IdsList_", PeerQos::kDefault);
  const int tf = peer.subscribe("rt/tf", "tf2_msgs::msg::dds_::TFMessage_", PeerQos::kTf);
  const int tf_static = peer.subscribe("rt/tf_static", "tf2_msgs::msg::dds_::TFMessage_", PeerQos::kLatched);
  const int pointing =
      peer.subscribe("rt/attentiond/pointing", "attention_msgs::msg::dds_::PointingGesture_", PeerQos::kDefault);
  const int markers =
      peer.subscribe("rt/attentiond/markers", "visualization_msgs::msg::dds_::MarkerArray_", PeerQos::kDefault);
  const int diag = peer.subscribe("rt/diagnostics", "diagnostic_msgs::msg::dds_::DiagnosticArray_", PeerQos::kDefault);
  const int graph =
      peer.subscribe("ros_discovery_info", "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_", PeerQos::kLatched);
  const int cloud = peer.subscribe("rt/tof/points", "sensor_msgs::msg::dds_::PointCloud2_", PeerQos::kSensor);
  const int showing =
      peer.subscribe("rt/attentiond/showing", "attention_msgs::msg::dds_::ShowingGesture_", PeerQos::kDefault);
  const int scan_low = peer.subscribe("rt/scan_low", "sensor_msgs::msg::dds_::LaserScan_", PeerQos::kSensor);
  const int scan_high = peer.subscribe("rt/scan_high", "sensor_msgs::msg::dds_::LaserScan_", PeerQos::kSensor);
  const int joints = peer.subscribe("rt/joint_states", "sensor_msgs::msg::dds_::JointState_", PeerQos::kDefault);

  std::atomic<std::int64_t> origin_ns{0};
  daemon::Options o;
  o.fake = true;
  o.ros2 = true;
  o.print_events = 0;
  o.socket_path = "/tmp/att-ros2-peer-" + std::to_string(::getpid()) + ".sock";
  // the fake config with the optional ToF cloud on
  o.config_path = "/tmp/att-ros2-peer-" + std::to_string(::getpid()) + ".yaml";
  o.scenario = std::string(ATT_SOURCE_ROOT) + "/config/scenarios/demo.yaml";
  {
    std::ifstream in(std::string(ATT_SOURCE_ROOT) + "/config/attentiond-fake.yaml");
    std::ofstream out(o.config_path);
    // and three tf frames renamed (ros2.*_frame): the sink must use the configured names
    out << in.rdbuf() << "\nros2: {tof_cloud: true, scans: true, joint_states: true, laser_low_frame: front_laser, "
                         "tof_frame: depth_optical, body_frame_prefix: human_}\n";
  }
  o.extra_sinks.push_back([&]() -> std::unique_ptr<daemon::Sink> { return std::make_unique<OriginProbe>(origin_ns); });
  daemon::Daemon d(o);
  d.start();
  const auto t_start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t_start < std::chrono::seconds(40) && peer.samples(pointing).empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // then she shows the cornflakes (~3.5 s after the pointing in the demo)
  while (std::chrono::steady_clock::now() - t_start < std::chrono::seconds(60) && peer.samples(showing).empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // a late joiner gets /tf_static (TRANSIENT_LOCAL), written long before it existed
  const int late_static = peer.subscribe("rt/tf_static", "tf2_msgs::msg::dds_::TFMessage_", PeerQos::kLatched);
  for (int i = 0; i < 100 && peer.samples(late_static).empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  d.stop();
  EXPECT_EQ(peer.samples(late_static).size(), 1u) << "a late-joining /tf_static reader";

  // ---- the node ----
  const auto infos = peer.samples(graph);
  ASSERT_FALSE(infos.empty()) << "no ros_discovery_info";
  const auto info = decode_participant_info(infos.back().bytes, 24);  // Humble layout (the default)
  ASSERT_EQ(info.nodes.size(), 1u);
  EXPECT_EQ(info.nodes[0].name, "attentiond");
  EXPECT_EQ(info.nodes[0].ns, "/");
  EXPECT_GE(info.nodes[0].writers.size(), 7u);
  for (int i = 16; i < 24; ++i) EXPECT_EQ(info.gid[static_cast<std::size_t>(i)], 0) << "Humble Gid: 16 bytes + zeros";

  // ---- the ToF cloud (ros2.tof_cloud): organised x y z intensity in tof_optical ----
  std::remove(o.config_path.c_str());
  const auto clouds = peer.samples(cloud);
  EXPECT_GE(clouds.size(), 10u) << "/tof/points (BEST_EFFORT)";
  std::size_t finite = 0, points = 0, far = 0;
  for (const auto& s : clouds) {
    Dec dc(s.bytes);
    const RosHeader h = dc.header();
    EXPECT_EQ(h.frame_id, "depth_optical");
    const auto height = dc.get<uint32_t>(), width = dc.get<uint32_t>();
    std::vector<std::string> names;
    for (uint32_t i = 0, n = dc.count(); i < n; ++i) {
      names.push_back(dc.get<std::string>());
      EXPECT_EQ(dc.get<uint32_t>(), 4 * i);   // offset
      EXPECT_EQ(dc.get<uint8_t>(), 7);        // FLOAT32
      EXPECT_EQ(dc.get<uint32_t>(), 1u);      // count
    }
    EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity"}));
    EXPECT_FALSE(dc.get<bool>());
    const auto point_step = dc.get<uint32_t>(), row_step = dc.get<uint32_t>();
    EXPECT_EQ(point_step, 16u);
    EXPECT_EQ(row_step, 16u * width);
    const auto data = dc.gid(dc.count());
    ASSERT_EQ(data.size(), static_cast<std::size_t>(row_step) * height);
    EXPECT_GT(height * width, 1000u);
    for (std::size_t i = 0; i + 16 <= data.size(); i += 16) {
      float p[4];
      std::memcpy(p, data.data() + i, 16);
      ++points;
      if (!std::isfinite(p[2])) continue;
      ++finite;
      if (!(p[2] > 0.f && p[2] < 10.f)) ++far;
    }
  }
  std::fprintf(stderr, "peer: %zu clouds, %zu of %zu points with depth\n", clouds.size(), finite, points);

  // ---- the scans (ros2.scans): both lasers in their frames, ranges within the limits ----
  for (const auto& [topic, frame] : {std::pair{scan_low, "front_laser"}, std::pair{scan_high, "laser_high"}}) {
    const auto scans = peer.samples(topic);
    EXPECT_GE(scans.size(), 100u) << frame << " (BEST_EFFORT, 40 Hz)";
    std::size_t in_range = 0, n = 0;
    for (const auto& sc : scans) {
      Dec dc(sc.bytes);
      EXPECT_EQ(dc.header().frame_id, frame);
      const float amin = dc.get<float>(), amax = dc.get<float>(), inc = dc.get<float>();
      dc.get<float>(), dc.get<float>();  // time_increment, scan_time
      const float rmin = dc.get<float>(), rmax = dc.get<float>();
      std::vector<float> ranges;
      for (uint32_t i = 0, c = dc.count(); i < c; ++i) ranges.push_back(dc.get<float>());
      ASSERT_GT(ranges.size(), 100u) << frame;
      EXPECT_GT(inc, 0.f);
      EXPECT_NEAR(amax, amin + inc * static_cast<float>(ranges.size() - 1), 1e-4) << frame;
      for (float r : ranges) {
        ++n;
        if (r >= rmin && r <= rmax) ++in_range;
      }
    }
    std::fprintf(stderr, "peer: %zu %s scans, %zu of %zu ranges within the limits\n", scans.size(), frame, in_range, n);
    EXPECT_GT(in_range, n / 2) << frame << ": the demo's room is around the robot";
  }

  // ---- the joint states (ros2.joint_states): the head's three joints ----
  const auto js = peer.samples(joints);
  EXPECT_GE(js.size(), 20u) << "/joint_states";
  for (const auto& sj : js) {
    Dec dc(sj.bytes);
    EXPECT_EQ(dc.header().frame_id, "base_link");
    EXPECT_EQ(dc.strings(), (std::vector<std::string>{"torso_yaw", "neck_pan", "neck_tilt"}));
    std::vector<double> pos, vel;
    for (uint32_t i = 0, c = dc.count(); i < c; ++i) pos.push_back(dc.get<double>());
    for (uint32_t i = 0, c = dc.count(); i < c; ++i) vel.push_back(dc.get<double>());
    ASSERT_EQ(pos.size(), 3u);
    ASSERT_EQ(vel.size(), 3u);
    for (double p : pos) EXPECT_LT(std::abs(p), 3.2) << "a joint angle (rad)";
  }
  EXPECT_GT(finite, points / 10) << "the demo's room is in front of the camera";
  EXPECT_EQ(far, 0u) << "depth in (0, 10) m where finite";

  // ---- ground truth: the same scenario, t = 0 at the daemon's origin ----
  sim::World world(sim::load_scenario(std::string(ATT_SOURCE_ROOT) + "/config/scenarios/demo.yaml"), hal::RobotGeometry{},
                   sim::SensorProfiles{});
  const hal::Time origin{hal::Duration(origin_ns.load())};
  world.set_t0(origin);
  // ROS stamps are wall-clock: back to the steady clock with the same offset the sink takes
  const auto wall_minus_steady = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch()) -
                                 hal::Clock::now().time_since_epoch();
  auto to_hal = [&](const RosTime& s) {
    return hal::Time(hal::Duration(std::int64_t(s.sec) * 1000000000 + s.nanosec) - wall_minus_steady);
  };

  // ---- /people: every person near a person of the ground truth ----
  const auto people_samples = peer.samples(people);
  ASSERT_GT(people_samples.size(), 20u);
  std::size_t persons = 0, near = 0;
  std::set<std::string> ids_seen;
  for (const auto& s : people_samples) {
    const PeopleMsg m = decode_people(s.bytes);
    EXPECT_EQ(m.header.frame_id, "odom");
    const sim::GroundTruth gt = world.ground_truth(to_hal(m.header.stamp));
    for (const auto& p : m.people) {
      ++persons;
      ids_seen.insert(p.name);
      ASSERT_EQ(p.tagnames.size(), p.tags.size());
      double best = 1e9;
      for (const auto& t : gt.persons)
        if (t.present) best = std::min(best, std::hypot(t.position_m.x() - p.position.x, t.position_m.y() - p.position.y));
      if (best < 0.5) ++near;
    }
  }
  // scan stamp (the tracks' stamp, wall clock) -> the sample at the peer: printed, not asserted
  // (a timing on a loaded 2-core machine; docs/ros2.md gives the figures)
  std::vector<double> lat_ms;
  for (const auto& s : people_samples) {
    const PeopleMsg m = decode_people(s.bytes);
    if (m.people.empty()) continue;
    const double rx = std::chrono::duration<double>(s.received.time_since_epoch()).count();
    lat_ms.push_back((rx - m.header.stamp.seconds()) * 1e3);
  }
  std::sort(lat_ms.begin(), lat_ms.end());
  if (!lat_ms.empty())
    std::fprintf(stderr, "peer: scan stamp -> /people at the peer over %zu samples: p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
                 lat_ms.size(), lat_ms[lat_ms.size() / 2], lat_ms[std::min(lat_ms.size() - 1, lat_ms.size() * 99 / 100)],
                 lat_ms.back());
  std::fprintf(stderr, "peer: %zu /people samples, %zu persons, %zu within 0.5 m of the truth; ids:", people_samples.size(),
               persons, near);
  for (const auto& id : ids_seen) std::fprintf(stderr, " %s", id.c_str());
  std::fprintf(stderr, "\n");
  ASSERT_GT(persons, 20u);
  EXPECT_GE(double(near) / double(persons), 0.9) << near << " of " << persons << " persons within 0.5 m of the truth";

  // ---- /humans/bodies/tracked: the same ids; /tf: body_<id> frames ----
  std::set<std::string> body_ids;
  for (const auto& s : peer.samples(bodies))
    for (const auto& id : decode_ids(s.bytes).ids) body_ids.insert(id);
  EXPECT_EQ(body_ids, ids_seen);
  std::set<std::string> frames;
  bool base = false;
  for (const auto& s : peer.samples(tf))
    for (const auto& t : decode_tf(s.bytes)) {
      frames.insert(t.child);
      base = base || (t.child == "base_link" && t.header.frame_id == "odom");
    }
  EXPECT_TRUE(base) << "odom -> base_link";
  for (const char* f : {"torso_yaw_link", "neck_pan_link", "neck_tilt_link"}) EXPECT_TRUE(frames.count(f)) << f;
  // the fixed mounts: on /tf_static once (RELIABLE, TRANSIENT_LOCAL: this reader matched
  // it), not on /tf
  const auto statics = peer.samples(tf_static);
  ASSERT_EQ(statics.size(), 1u) << "/tf_static is written once";
  std::map<std::string, std::string> mounts;
  for (const auto& t : decode_tf(statics[0].bytes)) mounts[t.child] = t.header.frame_id;
  EXPECT_EQ(mounts["front_laser"], "base_link");
  EXPECT_EQ(mounts["laser_high"], "base_link");
  EXPECT_EQ(mounts["colour_optical"], "neck_tilt_link");
  EXPECT_EQ(mounts["depth_optical"], "neck_tilt_link");
  EXPECT_EQ(mounts.size(), 4u);
  for (const auto& [child, parent] : mounts) EXPECT_FALSE(frames.count(child)) << child << " also on /tf";

  // ---- the RViz markers: a cylinder per person, the pointing ray; gone ones deleted ----
  std::map<std::string, int> adds, deletes;
  for (const auto& s : peer.samples(markers))
    for (const auto& m : decode_markers(s.bytes)) (m.action == 2 ? deletes : adds)[m.ns]++;
  EXPECT_GT(adds["persons"], 20);
  EXPECT_GT(adds["person_ids"], 20);
  EXPECT_GE(adds["pointing_rays"], 1);
  for (const auto& id : ids_seen) EXPECT_TRUE(frames.count("human_" + id)) << "human_" << id;

  // ---- the pointing gesture: at the target the person points at ----
  const auto gestures = peer.samples(pointing);
  ASSERT_FALSE(gestures.empty()) << "no pointing gesture in 40 s";
  const PointingMsg g = decode_pointing(gestures.front().bytes);
  const sim::GroundTruth gt = world.ground_truth(to_hal(g.header.stamp));
  std::string pointed;
  for (const auto& t : gt.persons)
    if (!t.pointed_target.empty()) pointed = t.pointed_target;
  EXPECT_EQ(pointed, "picture") << "the demo's pointing gesture";
  EXPECT_EQ(g.target, pointed);
  std::fprintf(stderr, "peer: %zu pointing gestures; first by %s at '%s' (truth '%s'), angle %.3f rad\n", gestures.size(),
               g.person_id.c_str(), g.target.c_str(), pointed.c_str(), g.angle);
  EXPECT_TRUE(ids_seen.count(g.person_id)) << "gesture by person '" << g.person_id << "'";
  EXPECT_NEAR(std::hypot(g.eye_hand_direction.x, g.eye_hand_direction.y, g.eye_hand_direction.z), 1.0, 1e-6);
  // the elbow-hand ray (forearm) of the same gesture: a unit direction from an elbow that is
  // an arm's part away from the eye, close to the eye-hand direction (both point at the target)
  const auto& eo = g.eye_hand_origin;
  const auto& ed = g.eye_hand_direction;
  const auto& bo = g.elbow_hand_origin;
  const auto& bd = g.elbow_hand_direction;
  EXPECT_NEAR(std::hypot(bd.x, bd.y, bd.z), 1.0, 1e-6) << "elbow-hand direction";
  const double eye_elbow = std::hypot(bo.x - eo.x, bo.y - eo.y, bo.z - eo.z);
  const double between = std::acos(std::clamp(bd.x * ed.x + bd.y * ed.y + bd.z * ed.z, -1.0, 1.0));
  std::fprintf(stderr, "peer: elbow-hand ray from (%.2f, %.2f, %.2f) dir (%.3f, %.3f, %.3f): %.2f m from the eye, %.3f rad from the eye-hand ray\n",
               bo.x, bo.y, bo.z, bd.x, bd.y, bd.z, eye_elbow, between);
  // (one run: 0.15 m from the eye, 0.067 rad between the rays)
  EXPECT_GT(eye_elbow, 0.05) << "the elbow-hand ray has an origin of its own, not the eye";
  EXPECT_LT(eye_elbow, 0.9) << "the elbow is on the pointing person's arm";
  EXPECT_GT(bo.z, 0.5) << "the elbow is above the floor";
  EXPECT_GT(between, 1e-4) << "a ray of its own, not a copy of the eye-hand ray";
  EXPECT_LT(between, 0.35) << "elbow-hand and eye-hand rays point the same way (within 20 deg)";
  EXPECT_NEAR(g.target_position.x, 0.0, 1e-6);  // the scenario's picture at (0, -2.95, 1.5)
  EXPECT_NEAR(g.target_position.y, -2.95, 1e-6);

  // ---- the showing gesture: the cornflakes box, by the pointing person ----
  const auto shows = peer.samples(showing);
  ASSERT_FALSE(shows.empty()) << "no showing gesture within 60 s";
  const ShowingMsg sg = decode_showing(shows.front().bytes);
  std::fprintf(stderr, "peer: %zu showing gestures; first by %s: '%s' score %.2f at (%.2f, %.2f, %.2f) size (%.2f, %.2f, %.2f)\n",
               shows.size(), sg.person_id.c_str(), sg.object.c_str(), sg.score, sg.position.x, sg.position.y,
               sg.position.z, sg.size.x, sg.size.y, sg.size.z);
  EXPECT_EQ(sg.object, "cornflakes");
  EXPECT_EQ(sg.header.frame_id, "odom");
  EXPECT_TRUE(ids_seen.count(sg.person_id)) << "showing by person '" << sg.person_id << "'";
  EXPECT_GT(sg.score, 0.0);
  EXPECT_LE(sg.score, 1.0);
  EXPECT_GT(sg.size.x * sg.size.y * sg.size.z, 0.0) << "a box";
  {
    const sim::GroundTruth sgt = world.ground_truth(to_hal(sg.header.stamp));
    double nearest = 1e9;
    for (const auto& t : sgt.persons)
      if (t.present) nearest = std::min(nearest, std::hypot(t.position_m.x() - sg.position.x, t.position_m.y() - sg.position.y));
    EXPECT_LT(nearest, 1.0) << "the box is held by a person of the truth";
  }

  // ---- /diagnostics: every device, as status reports it ----
  const auto diags = peer.samples(diag);
  ASSERT_FALSE(diags.empty());
  const DiagArrayMsg da = decode_diagnostics(diags.back().bytes);
  std::set<std::string> names;
  for (const auto& s : da.status) {
    names.insert(s.name);
    // the level is status's health of the device (under load a simulated drive may fault)
    std::string health;
    for (const auto& kv : s.values)
      if (kv.key == "health") health = kv.value;
    const int want = health == "ok" ? 0 : health == "degraded" ? 1 : health == "failed" ? 2 : 3;
    EXPECT_EQ(s.level, want) << s.name << ": " << s.message;
    EXPECT_FALSE(health.empty()) << s.name;
  }
  EXPECT_TRUE(names.count("attentiond: laser_low")) << da.status.size() << " statuses";
  EXPECT_GE(da.status.size(), 6u);
}

// geometry_msgs/PointStamped as CDR, written by hand (header stamp, frame_id, point)
std::vector<std::uint8_t> point_stamped(const std::string& frame, double x, double y, double z) {
  std::vector<std::uint8_t> b = {0x00, 0x01, 0x00, 0x00};
  auto put = [&b](const void* p, std::size_t n, std::size_t align) {
    while ((b.size() - 4) % align) b.push_back(0);
    b.insert(b.end(), static_cast<const std::uint8_t*>(p), static_cast<const std::uint8_t*>(p) + n);
  };
  const std::int32_t sec = 1;
  const std::uint32_t nsec = 0, len = static_cast<std::uint32_t>(frame.size() + 1);
  put(&sec, 4, 4);
  put(&nsec, 4, 4);
  put(&len, 4, 4);
  put(frame.c_str(), len, 1);
  for (double v : {x, y, z}) put(&v, 8, 8);
  return b;
}

TEST(Ros2Peer, BadLookAtSamplesAreDroppedAndTheDaemonStaysUp) {
  const std::string others = non_loopback_interfaces();
  ASSERT_TRUE(others.empty()) << "network interfaces besides lo: " << others << "-- run through tests/dds/netns.sh";
  daemon::init_logging("warn");
  ::setenv("ROS_DOMAIN_ID", "24", 1);
  FastDdsPeer peer(24, std::string(ATT_SOURCE_ROOT) + "/config/dds/fastdds-loopback.xml");
  const int w = peer.advertise("rt/attentiond/look_at", "geometry_msgs::msg::dds_::PointStamped_", PeerQos::kDefault);
  daemon::Options o;
  o.fake = true;
  o.ros2 = true;
  o.print_events = 0;
  o.socket_path = "/tmp/att-ros2-bad-" + std::to_string(::getpid()) + ".sock";
  daemon::Daemon d(o);
  d.start();
  for (int i = 0; i < 100 && peer.matched_readers(w) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(peer.matched_readers(w), 1);
  // discovery is not symmetric: the daemon's reader must have matched the peer's writer
  // too, or it drops the first samples as coming from a writer it does not know yet
  auto look_at_state = [&o] {
    nlohmann::json la;
    att::ctl::Client c(o.socket_path);
    const auto st = c.request("status");
    for (const auto& s : st["result"]["sinks"])
      if (s["name"] == "ros2") la = s["state"]["look_at"];
    if (la.is_null()) std::fprintf(stderr, "peer: status without the ros2 sink's look_at: %s\n", st.dump().substr(0, 300).c_str());
    return la;
  };
  for (int i = 0; i < 100; ++i) {
    const auto la = look_at_state();
    if (!la.is_null() && la.value("matched_writers", 0) >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  const auto good = point_stamped("odom", 2.0, 1.0, 1.5);
  std::vector<std::uint8_t> short_sample(good.begin(), good.begin() + 10);
  std::vector<std::uint8_t> bad_encapsulation = good;
  bad_encapsulation[1] = 0x0a;  // not CDR_LE / CDR_BE: an XCDR2 kind no ROS 2 layer writes
  std::vector<std::uint8_t> huge = good;
  huge[12] = 0xf0, huge[13] = 0xff, huge[14] = 0xff, huge[15] = 0x7f;  // frame_id length 2 GB
  const std::vector<std::vector<std::uint8_t>> malformed = {short_sample, bad_encapsulation, huge, {}};
  for (const auto& b : malformed) EXPECT_TRUE(peer.write(w, b));
  // well-formed but refused: an unknown frame, NaN (the socket's look_at validation), no frame
  EXPECT_TRUE(peer.write(w, point_stamped("map", 1, 1, 1)));
  EXPECT_TRUE(peer.write(w, point_stamped("odom", std::nan(""), 1, 1)));
  EXPECT_TRUE(peer.write(w, point_stamped("", 1, 0, 0)));
  EXPECT_TRUE(peer.write(w, good));

  nlohmann::json la;
  const auto t0 = std::chrono::steady_clock::now();
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    la = look_at_state();
  } while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10) &&
           (la.is_null() || la["accepted"].get<int>() + la["rejected"].get<int>() < 4));
  std::fprintf(stderr, "peer: look_at state %s\n", la.dump().c_str());
  ASSERT_FALSE(la.is_null());
  // the malformed samples never reach the sink: Cyclone drops them while deserialising
  // and logs a warning for each, which drivers/dds counts
  EXPECT_EQ(la["received"], 4) << "only the four well-formed samples arrive";
  EXPECT_EQ(la["dds_malformed"], 3) << "short, wrong encapsulation and 2 GB counted from Cyclone's log (the empty one "
                                      "shows up nowhere)";
  EXPECT_EQ(la["accepted"], 1);
  EXPECT_EQ(la["rejected"], 3);
  // the daemon is up and answers; the good look_at went through the socket's operation
  att::ctl::Client c(o.socket_path);
  EXPECT_TRUE(c.request("ping")["ok"].get<bool>());
  d.stop();
}

}  // namespace
