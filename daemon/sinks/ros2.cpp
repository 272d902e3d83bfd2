#include "daemon/sinks/ros2.hpp"

#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "daemon/settings.hpp"
#include "daemon/sinks/diagnostics.hpp"
#include "daemon/sinks/scene.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/ros2msg/convert.hpp"
#include "ros2_types.h"

namespace att::daemon {

namespace {

using dds::Qos;

char* cstr(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class Seq, class T>
Seq seq(std::vector<T>& v) {
  return Seq{static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()), v.empty() ? nullptr : v.data(), false};
}

// ros2msg (daemon/sinks/scene.*) -> the idlc C types; pointers into the ros2msg message,
// which outlives the dds_write.
builtin_interfaces_msg_dds__Time_ c(const ros2msg::Time& t) { return {t.sec, t.nanosec}; }
builtin_interfaces_msg_dds__Duration_ c(const ros2msg::Duration& t) { return {t.sec, t.nanosec}; }
std_msgs_msg_dds__Header_ c(const ros2msg::Header& h) { return {c(h.stamp), cstr(h.frame_id)}; }
geometry_msgs_msg_dds__Point_ c(const ros2msg::Point& p) { return {p.x, p.y, p.z}; }
geometry_msgs_msg_dds__Vector3_ c(const ros2msg::Vector3& p) { return {p.x, p.y, p.z}; }
geometry_msgs_msg_dds__Quaternion_ c(const ros2msg::Quaternion& q) { return {q.x, q.y, q.z, q.w}; }
geometry_msgs_msg_dds__Pose_ c(const ros2msg::Pose& p) { return {c(p.position), c(p.orientation)}; }
std_msgs_msg_dds__ColorRGBA_ c(const ros2msg::ColorRGBA& k) { return {k.r, k.g, k.b, k.a}; }
dds_sequence_uint8 bytes(const std::vector<uint8_t>& v) {
  return {static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()), const_cast<uint8_t*>(v.data()), false};
}

/// Strings and string lists whose storage outlives one dds_write.
struct Strings {
  std::vector<std::string> s;
  std::vector<std::vector<char*>> lists;
  void clear() { s.clear(); lists.clear(); }
  char* add(std::string v) {
    s.push_back(std::move(v));
    return cstr(s.back());
  }
};

class Ros2Sink : public Sink {
 public:
  Ros2Sink(const Ros2Params& p, const hal::RobotGeometry& geometry, bool fake) : p_(p), geometry_(geometry) {
    dds::ParticipantOptions o;
    std::tie(o.domain, o.config_file) = dds_domain_and_config(p, fake);
    config_used_ = o.config_file.empty() ? "cyclone default" : o.config_file;
    domain_ = o.domain;
    pp_ = dds::shared_participant(o);  // shared with the ros2 drivers (drivers/ros2in)
    const std::string pre = p.ns == "/" ? "rt/" : "rt" + p.ns + "/";
    tf_ = writer("rt/tf", &tf2_msgs_msg_dds__TFMessage__desc, "tf2_msgs/msg/TFMessage", Qos::kTf);
    tf_static_ = writer("rt/tf_static", &tf2_msgs_msg_dds__TFMessage__desc, "tf2_msgs/msg/TFMessage", Qos::kLatched);
    markers_ = writer(pre + "attentiond/markers", &visualization_msgs_msg_dds__MarkerArray__desc,
                      "visualization_msgs/msg/MarkerArray", Qos::kDefault);
    people_ = writer(pre + "people", &people_msgs_msg_dds__People__desc, "people_msgs/msg/People", Qos::kDefault);
    people_topic_ = pre.substr(2) + "people";
    bodies_ = writer(pre + "humans/bodies/tracked", &hri_msgs_msg_dds__IdsList__desc, "hri_msgs/msg/IdsList",
                     Qos::kDefault);
    pointing_ = writer(pre + "attentiond/pointing", &attention_msgs_msg_dds__PointingGesture__desc,
                       "attention_msgs/msg/PointingGesture", Qos::kDefault);
    showing_ = writer(pre + "attentiond/showing", &attention_msgs_msg_dds__ShowingGesture__desc,
                      "attention_msgs/msg/ShowingGesture", Qos::kDefault);
    diag_ = writer(pre + "diagnostics", &diagnostic_msgs_msg_dds__DiagnosticArray__desc,
                   "diagnostic_msgs/msg/DiagnosticArray", Qos::kDefault);
    if (p.scans) {
      scan_low_ = writer(pre + "scan_low", &sensor_msgs_msg_dds__LaserScan__desc, "sensor_msgs/msg/LaserScan", Qos::kSensor);
      scan_high_ = writer(pre + "scan_high", &sensor_msgs_msg_dds__LaserScan__desc, "sensor_msgs/msg/LaserScan", Qos::kSensor);
    }
    if (p.tof_cloud)
      cloud_ = writer(pre + "tof/points", &sensor_msgs_msg_dds__PointCloud2__desc, "sensor_msgs/msg/PointCloud2",
                      Qos::kSensor);
    if (p.joint_states)
      joints_ = writer(pre + "joint_states", &sensor_msgs_msg_dds__JointState__desc, "sensor_msgs/msg/JointState",
                       Qos::kDefault);
    look_at_topic_ = pre.substr(2) + "attentiond/look_at";
    look_at_ = pp_->reader(pre + "attentiond/look_at", &geometry_msgs_msg_dds__PointStamped__desc,
                           "geometry_msgs/msg/PointStamped", Qos::kDefault);
    graph_ = std::make_unique<dds::Graph>(*pp_, dds::parse_distro(p.distribution), p.ns, "attentiond");
    publish_graph();
  }

  const char* name() const override { return "ros2"; }
  Topics consumes() const override {
    Topics t = topics({Topic::kEvents, Topic::kTracks, Topic::kOdometry, Topic::kJoints});
    if (p_.scans) t |= topics({Topic::kScanLow, Topic::kScanHigh});
    if (p_.tof_cloud) t |= topics({Topic::kTof});
    return t;
  }
  void attach(SinkPort& port, const SinkContext& ctx) override {
    port_ = &port;
    port.wake_on(topics({Topic::kTracks}));  // the tracker's publish wakes this thread: no poll
    ctx_ = ctx;
    timings_.reserve(kTimings);
    // ROS stamps are wall-clock (system_clock) times of the samples' steady-clock stamps
    wall_minus_steady_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::system_clock::now().time_since_epoch()) -
                         hal::Clock::now().time_since_epoch();
    SceneParams sp;
    sp.origin = ctx.origin;
    sp.epoch_ns = (ctx.origin.time_since_epoch() + wall_minus_steady_).count();  // wall-clock stamps
    sp.frames.odom = p_.odom_frame;
    sp.frames.base = p_.base_frame;
    sp.frames.laser_low = p_.laser_low_frame;
    sp.frames.laser_high = p_.laser_high_frame;
    sp.frames.torso = p_.torso_frame;
    sp.frames.neck_pan = p_.neck_pan_frame;
    sp.frames.neck_tilt = p_.neck_tilt_frame;
    sp.frames.colour = p_.colour_frame;
    sp.frames.tof = p_.tof_frame;
    sp.frames.body_prefix = p_.body_frame_prefix;
    scene_ = std::make_unique<SceneBuilder>(geometry_, sp);
  }

  void run(const std::atomic<bool>& stop, LoopStats& ls) override {
    // the ros2 drivers' readers were made after this sink (devices after sinks): the node
    // graph lists them too
    if (pp_->readers().size() != graph_readers_) publish_graph();
    auto next_diag = hal::Clock::now();
    while (!stop.load()) {
      ls.beat(hal::Clock::now());
      // woken by every tracks update (wake_on), every event and (ros2.scans) every scan;
      // the timeout paces the rest (look_at, expiring gesture markers, /diagnostics)
      port_->bell().wait(kIdle);
      const auto work_start = hal::Clock::now();
      woken_ = work_start;
      if (port_->odometry()->update()) have_odom_ = true;
      const bool joints = port_->joints()->update();
      have_joints_ = have_joints_ || joints;
      if (port_->tracks()->update()) on_tracks(port_->tracks()->read());  // first: /people's latency
      port_->drain_events([this](const Event& e) { on_event(e); });
      write_markers(scene_->expire(hal::Clock::now()));
      if (p_.scans) {
        drain_scans(Topic::kScanLow, scan_low_, p_.laser_low_frame);
        drain_scans(Topic::kScanHigh, scan_high_, p_.laser_high_frame);
      }
      if (p_.tof_cloud) drain_tof();
      if (p_.joint_states && joints) on_joints(port_->joints()->read());
      take_look_at();
      const auto now = hal::Clock::now();
      if (now >= next_diag) {
        next_diag = now + hal::from_seconds(p_.diagnostics_period_s);
        ask_status();
      }
      publish_diagnostics();
      ls.loop_done(hal::Clock::now() - work_start);  // the pass's work (conversion + DDS writes)
    }
  }

  std::vector<SinkOp> ops() override {
    return {{"ros2_timing", [this](const nlohmann::json&) { return timing_json(); }}};
  }

  nlohmann::json status() const override {
    nlohmann::json w = nlohmann::json::array();
    for (const auto& [topic, e] : named_) w.push_back({{"topic", topic}, {"matched_readers", dds::matched_readers(e)}});
    std::lock_guard<std::mutex> l(mu_);
    return {{"dds", "up"},
            {"domain_id", domain_},
            {"config", config_used_},
            {"distribution", p_.distribution},
            {"writers", w},
            {"written", written_},
            {"write_errors", write_errors_},
            {"look_at", {{"topic", look_at_topic_},
                         {"matched_writers", dds::matched_writers(look_at_)},
                         {"received", look_at_received_},
                         {"accepted", look_at_accepted_},
                         {"rejected", look_at_rejected_},
                         {"last_error", look_at_error_},
                         {"dds_malformed", dds::deserialization_failures("rt" + look_at_topic_)},
                         {"dds_lost", dds::samples_lost(look_at_)},
                         {"dds_rejected", dds::samples_rejected(look_at_)}}}};
  }

 private:
  // where the time of scan stamp -> /people goes: per /people sample its stamp, when the
  // tracker published the tracks, when this thread woke to take them, when dds_write
  // returned (wall-clock ns, the stamps' clock); the last kTimings samples
  static constexpr std::size_t kTimings = 4096;
  struct Timing {
    std::int64_t stamp, published, woken, written;
  };
  std::int64_t wall_ns(hal::Time t) const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch() + wall_minus_steady_).count();
  }
  void timing(hal::Time stamp) {
    const Timing r{wall_ns(stamp), wall_ns(port_->tracks()->published_at()), wall_ns(woken_),
                   wall_ns(hal::Clock::now())};
    std::lock_guard<std::mutex> l(mu_);
    if (timings_.size() < kTimings) {
      timings_.push_back(r);
    } else {
      timings_[timings_next_] = r;
    }
    timings_next_ = (timings_next_ + 1) % kTimings;
  }
  nlohmann::json timing_json() const {
    std::lock_guard<std::mutex> l(mu_);
    nlohmann::json a = nlohmann::json::array(), b = a, c = a, d = a;
    const std::size_t n = timings_.size(), first = n < kTimings ? 0 : timings_next_;
    for (std::size_t i = 0; i < n; ++i) {
      const Timing& r = timings_[(first + i) % n];
      a.push_back(r.stamp);
      b.push_back(r.published);
      c.push_back(r.woken);
      d.push_back(r.written);
    }
    return {{"topic", people_topic_}, {"stamp_ns", a}, {"published_ns", b}, {"woken_ns", c}, {"written_ns", d}};
  }

  static constexpr auto kIdle = std::chrono::milliseconds(20);  // longest wait without a bell
  void publish_graph() {
    graph_->publish();
    graph_readers_ = pp_->readers().size();
  }
  dds_entity_t writer(const std::string& topic, const dds_topic_descriptor_t* d, const char* type, Qos q) {
    const dds_entity_t e = pp_->writer(topic, d, type, q);
    named_.emplace_back(topic.substr(2), e);  // ROS name: without "rt"
    return e;
  }
  void write(dds_entity_t w, const void* sample) {
    const dds_return_t rc = dds_write(w, sample);
    std::lock_guard<std::mutex> l(mu_);
    (rc == DDS_RETCODE_OK ? written_ : write_errors_)++;
  }
  builtin_interfaces_msg_dds__Time_ stamp(hal::Time t) const {  // the same clock as the scene's stamps
    const auto ns = t.time_since_epoch() + wall_minus_steady_;
    const std::int64_t n = std::chrono::duration_cast<std::chrono::nanoseconds>(ns).count();
    builtin_interfaces_msg_dds__Time_ out;
    out.sec = static_cast<int32_t>(n / 1000000000);
    out.nanosec = static_cast<uint32_t>(n % 1000000000);
    return out;
  }
  std_msgs_msg_dds__Header_ header(hal::Time t, const std::string& frame) const {
    return std_msgs_msg_dds__Header_{stamp(t), cstr(frame)};
  }

  void on_tracks(const core::people::Tracks& tracks) {
    hal::Time t = tracks.empty() ? hal::Clock::now() : tracks.front().stamp;
    for (const auto& k : tracks) t = std::max(t, k.stamp);
    strings_.clear();
    ids_.clear();
    persons_.clear();
    strings_.s.reserve(tracks.size() * 4 + 4);
    strings_.lists.reserve(tracks.size() * 2);
    for (const auto& k : tracks) {
      char* id = strings_.add(std::to_string(k.id));
      ids_.push_back(id);
      people_msgs_msg_dds__Person_ pm{};
      pm.name = id;
      pm.position = {k.position_odom_m.x(), k.position_odom_m.y(), 0.0};
      pm.velocity = {k.velocity_odom_m_s.x(), k.velocity_odom_m_s.y(), 0.0};
      pm.reliability = k.state == core::people::TrackState::kVerified ? std::max(k.detection_rate, 0.5)
                                                                      : 0.5 * k.detection_rate;
      auto& names = strings_.lists.emplace_back();
      auto& values = strings_.lists.emplace_back();
      names.push_back(strings_.add("state"));
      values.push_back(strings_.add(core::people::to_string(k.state)));
      names.push_back(strings_.add("face"));
      values.push_back(strings_.add(k.face_height_m > 0 ? "true" : "false"));
      pm.tagnames = seq<dds_sequence_string>(names);
      pm.tags = seq<dds_sequence_string>(values);
      persons_.push_back(pm);
    }
    people_msgs_msg_dds__People_ people{header(t, p_.odom_frame), seq<dds_sequence_people_msgs_msg_dds__Person_>(persons_)};
    write(people_, &people);
    timing(t);
    hri_msgs_msg_dds__IdsList_ ids{header(t, p_.odom_frame), seq<dds_sequence_string>(ids_)};
    write(bodies_, &ids);
    write_tf(scene_->tf(have_odom_ ? &port_->odometry()->read() : nullptr,
                        have_joints_ ? &port_->joints()->read() : nullptr, tracks, t));
    write_markers(scene_->persons(tracks, t));
  }

  // the fixed sensor mounts (base -> lasers, neck tilt -> cameras) go once on /tf_static
  // (RELIABLE, TRANSIENT_LOCAL, depth 1: late joiners get them), the rest on /tf
  void write_tf(const ros2msg::TFMessage& m) {
    const SceneFrames& f = scene_->params().frames;
    tfs_.clear();
    std::vector<geometry_msgs_msg_dds__TransformStamped_> statics;
    for (const auto& ts : m.transforms) {
      geometry_msgs_msg_dds__TransformStamped_ o{};
      o.header = c(ts.header);
      o.child_frame_id = cstr(ts.child_frame_id);
      o.transform.translation = c(ts.transform.translation);
      o.transform.rotation = c(ts.transform.rotation);
      const std::string& k = ts.child_frame_id;
      if (k == f.laser_low || k == f.laser_high || k == f.colour || k == f.tof) {
        if (!static_sent_) statics.push_back(o);
      } else {
        tfs_.push_back(o);
      }
    }
    if (!statics.empty()) {
      tf2_msgs_msg_dds__TFMessage_ st{seq<dds_sequence_geometry_msgs_msg_dds__TransformStamped_>(statics)};
      write(tf_static_, &st);
      static_sent_ = true;
    }
    if (tfs_.empty()) return;
    tf2_msgs_msg_dds__TFMessage_ tf{seq<dds_sequence_geometry_msgs_msg_dds__TransformStamped_>(tfs_)};
    write(tf_, &tf);
  }

  void write_markers(const ros2msg::MarkerArray& m) {
    if (m.markers.empty()) return;
    marks_.clear();
    points_.clear();
    colors_.clear();
    uvs_.clear();
    points_.reserve(m.markers.size());
    colors_.reserve(m.markers.size());
    uvs_.reserve(m.markers.size());
    for (const auto& k : m.markers) {
      visualization_msgs_msg_dds__Marker_ o{};
      o.header = c(k.header);
      o.ns = cstr(k.ns);
      o.id = k.id;
      o.type = k.type;
      o.action = k.action;
      o.pose = c(k.pose);
      o.scale = c(k.scale);
      o.color = c(k.color);
      o.lifetime = c(k.lifetime);
      o.frame_locked = k.frame_locked;
      auto& pts = points_.emplace_back();
      for (const auto& q : k.points) pts.push_back(c(q));
      o.points = seq<dds_sequence_geometry_msgs_msg_dds__Point_>(pts);
      auto& cols = colors_.emplace_back();
      for (const auto& q : k.colors) cols.push_back(c(q));
      o.colors = seq<dds_sequence_std_msgs_msg_dds__ColorRGBA_>(cols);
      o.texture_resource = cstr(k.texture_resource);
      o.texture.header = c(k.texture.header);
      o.texture.format = cstr(k.texture.format);
      o.texture.data = bytes(k.texture.data);
      auto& uv = uvs_.emplace_back();
      for (const auto& q : k.uv_coordinates) uv.push_back({q.u, q.v});
      o.uv_coordinates = seq<dds_sequence_visualization_msgs_msg_dds__UVCoordinate_>(uv);
      o.text = cstr(k.text);
      o.mesh_resource = cstr(k.mesh_resource);
      o.mesh_file.filename = cstr(k.mesh_file.filename);
      o.mesh_file.data = bytes(k.mesh_file.data);
      o.mesh_use_embedded_materials = k.mesh_use_embedded_materials;
      marks_.push_back(o);
    }
    visualization_msgs_msg_dds__MarkerArray_ a{seq<dds_sequence_visualization_msgs_msg_dds__Marker_>(marks_)};
    write(markers_, &a);
  }

  void on_event(const Event& e) {
    write_markers(scene_->on_event(e));
    if (e.kind == EventKind::kPointing) {
      attention_msgs_msg_dds__PointingGesture_ m{};
      const std::string id = e.person_id ? std::to_string(e.person_id) : "";
      const std::string target(e.name.view());
      m.header = header(e.stamp, p_.odom_frame);
      m.person_id = cstr(id);
      m.eye_hand_origin = {e.ray_origin[0], e.ray_origin[1], e.ray_origin[2]};
      m.eye_hand_direction = {e.ray_dir[0], e.ray_dir[1], e.ray_dir[2]};
      m.elbow_hand_origin = {e.elbow_origin[0], e.elbow_origin[1], e.elbow_origin[2]};
      m.elbow_hand_direction = {e.elbow_dir[0], e.elbow_dir[1], e.elbow_dir[2]};
      m.target = cstr(target);
      m.target_position = {e.x_m, e.y_m, e.z_m};
      m.distance = e.distance_m;
      m.angle = e.angle_rad;
      write(pointing_, &m);
    } else if (e.kind == EventKind::kShowing) {
      attention_msgs_msg_dds__ShowingGesture_ m{};
      const std::string id = e.person_id ? std::to_string(e.person_id) : "";
      const std::string object(e.name.view());
      m.header = header(e.stamp, p_.odom_frame);
      m.person_id = cstr(id);
      m.object = cstr(object);
      m.score = e.score;
      m.position = {e.x_m, e.y_m, e.z_m};
      m.size = {e.size_m[0], e.size_m[1], e.size_m[2]};
      write(showing_, &m);
    }
  }

  void drain_scans(Topic which, dds_entity_t w, const std::string& frame) {
    auto* q = port_->scans(which);
    while (const hal::LaserScan* s = q->pop()) {
      sensor_msgs_msg_dds__LaserScan_ m{};
      m.header = header(s->header.stamp, frame);
      m.angle_min = s->angle_min_rad;
      m.angle_increment = s->angle_increment_rad;
      m.angle_max = s->ranges_m.empty() ? s->angle_min_rad : s->angle(s->ranges_m.size() - 1);
      m.time_increment = s->time_increment_s;
      m.range_min = s->range_min_m;
      m.range_max = s->range_max_m;
      ranges_.assign(s->ranges_m.begin(), s->ranges_m.end());
      m.ranges = seq<dds_sequence_float>(ranges_);
      write(w, &m);
      q->release();
    }
  }

  // the ToF frame as an organised cloud (ros2msg::to_ros: x y z intensity, float32, NaN
  // where there is no depth) in the ToF optical frame, BEST_EFFORT like a camera driver's
  void drain_tof() {
    const SceneFrames& f = scene_->params().frames;
    auto* q = port_->tof();
    while (const hal::TofFrame* s = q->pop()) {
      ros2msg::to_ros(*s, cloud_msg_, f.tof);
      cloud_fields_.clear();
      for (const auto& k : cloud_msg_.fields)
        cloud_fields_.push_back({cstr(k.name), k.offset, k.datatype, k.count});
      sensor_msgs_msg_dds__PointCloud2_ m{};
      m.header = header(s->header.stamp, f.tof);
      m.height = cloud_msg_.height;
      m.width = cloud_msg_.width;
      m.fields = seq<dds_sequence_sensor_msgs_msg_dds__PointField_>(cloud_fields_);
      m.is_bigendian = cloud_msg_.is_bigendian;
      m.point_step = cloud_msg_.point_step;
      m.row_step = cloud_msg_.row_step;
      m.data = bytes(cloud_msg_.data);
      m.is_dense = cloud_msg_.is_dense;
      write(cloud_, &m);
      q->release();
    }
  }

  void on_joints(const hal::JointStates& j) {
    static const std::string names[hal::kJointCount] = {"torso_yaw", "neck_pan", "neck_tilt"};
    std::vector<char*> n;
    std::vector<double> pos, vel;
    for (std::size_t i = 0; i < hal::kJointCount; ++i) {
      n.push_back(cstr(names[i]));
      pos.push_back(j.position_rad[i]);
      vel.push_back(j.velocity_rad_s[i]);
    }
    std::vector<double> effort;
    sensor_msgs_msg_dds__JointState_ m{};
    m.header = header(j.header.stamp, p_.base_frame);
    m.name = seq<dds_sequence_string>(n);
    m.position = seq<dds_sequence_double>(pos);
    m.velocity = seq<dds_sequence_double>(vel);
    m.effort = seq<dds_sequence_double>(effort);
    write(joints_, &m);
  }

  // look_at from geometry_msgs/PointStamped: the socket's look_at op, through the request
  // channel (same validation: a NaN, a point too far, an unknown frame are rejected there)
  void take_look_at() {
    void* samples[8] = {};
    dds_sample_info_t info[8];
    const int n = dds_take(look_at_, samples, info, 8, 8);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const auto* m = static_cast<const geometry_msgs_msg_dds__PointStamped_*>(samples[i]);
      const std::string frame = m->header.frame_id ? m->header.frame_id : "";
      {
        std::lock_guard<std::mutex> l(mu_);
        ++look_at_received_;
      }
      nlohmann::json req = {{"id", "ros2"}, {"op", "look_at"}, {"point", {m->point.x, m->point.y, m->point.z}}};
      if (frame == p_.odom_frame) {
        req["frame"] = "odom";
      } else if (frame == p_.base_frame) {
        req["frame"] = "base";
      } else {
        reject("frame_id '" + frame + "' is neither " + p_.odom_frame + " nor " + p_.base_frame);
        continue;
      }
      const bool queued = ctx_.requests && ctx_.requests->submit(req.dump(), [this](std::string reply) {
        const auto j = nlohmann::json::parse(reply, nullptr, false);
        if (!j.is_discarded() && j.value("ok", false)) {
          std::lock_guard<std::mutex> l(mu_);
          ++look_at_accepted_;
        } else {
          reject(j.is_discarded() ? reply : j["error"].value("message", reply));
        }
      });
      if (!queued) reject("request channel full");
    }
    if (n > 0) dds_return_loan(look_at_, samples, n);
  }
  void reject(const std::string& why) {
    std::lock_guard<std::mutex> l(mu_);
    ++look_at_rejected_;
    look_at_error_ = why;
  }

  // /diagnostics from `status` (asked through the request channel: the server thread replies)
  void ask_status() {
    if (!ctx_.requests) return;
    ctx_.requests->submit(R"({"id":"ros2","op":"status"})", [this](std::string reply) {
      std::lock_guard<std::mutex> l(mu_);
      status_reply_ = std::move(reply);
    });
  }
  void publish_diagnostics() {
    std::string reply;
    {
      std::lock_guard<std::mutex> l(mu_);
      reply.swap(status_reply_);
    }
    if (reply.empty()) return;
    const auto j = nlohmann::json::parse(reply, nullptr, false);
    ros2msg::DiagnosticArray da;  // daemon/sinks/diagnostics.hpp, shared with the live view and the recorder
    if (j.is_discarded() || !diagnostics_from_status(j, da)) return;
    std::vector<diagnostic_msgs_msg_dds__DiagnosticStatus_> st;
    std::vector<std::vector<diagnostic_msgs_msg_dds__KeyValue_>> kvs;
    kvs.reserve(da.status.size());
    for (const auto& d : da.status) {
      diagnostic_msgs_msg_dds__DiagnosticStatus_ s{};
      s.level = d.level;
      s.name = cstr(d.name);
      s.message = cstr(d.message);
      s.hardware_id = cstr(d.hardware_id);
      auto& kv = kvs.emplace_back();
      for (const auto& v : d.values) kv.push_back({cstr(v.key), cstr(v.value)});
      s.values = seq<dds_sequence_diagnostic_msgs_msg_dds__KeyValue_>(kv);
      st.push_back(s);
    }
    diagnostic_msgs_msg_dds__DiagnosticArray_ m{header(hal::Clock::now(), ""),
                                                seq<dds_sequence_diagnostic_msgs_msg_dds__DiagnosticStatus_>(st)};
    write(diag_, &m);
  }

  Ros2Params p_;
  std::string config_used_;
  int domain_ = 0;
  std::shared_ptr<dds::Participant> pp_;
  std::unique_ptr<dds::Graph> graph_;
  std::size_t graph_readers_ = 0;
  std::vector<std::pair<std::string, dds_entity_t>> named_;
  dds_entity_t markers_ = 0;
  hal::RobotGeometry geometry_;
  std::unique_ptr<SceneBuilder> scene_;
  bool have_odom_ = false, have_joints_ = false;
  std::vector<visualization_msgs_msg_dds__Marker_> marks_;
  std::vector<std::vector<geometry_msgs_msg_dds__Point_>> points_;
  std::vector<std::vector<std_msgs_msg_dds__ColorRGBA_>> colors_;
  std::vector<std::vector<visualization_msgs_msg_dds__UVCoordinate_>> uvs_;
  bool static_sent_ = false;
  dds_entity_t tf_ = 0, tf_static_ = 0, people_ = 0, bodies_ = 0, pointing_ = 0, showing_ = 0, diag_ = 0;
  dds_entity_t scan_low_ = 0, scan_high_ = 0, joints_ = 0, look_at_ = 0, cloud_ = 0;
  ros2msg::PointCloud2 cloud_msg_;  // scratch (sink thread), its buffers reused
  std::vector<sensor_msgs_msg_dds__PointField_> cloud_fields_;
  std::string look_at_topic_;
  std::uint64_t look_at_received_ = 0, look_at_accepted_ = 0, look_at_rejected_ = 0;
  std::string look_at_error_;
  SinkPort* port_ = nullptr;
  SinkContext ctx_;
  std::chrono::nanoseconds wall_minus_steady_{0};
  // scratch, reused (sink thread)
  Strings strings_;
  std::vector<char*> ids_;
  std::vector<people_msgs_msg_dds__Person_> persons_;
  std::vector<geometry_msgs_msg_dds__TransformStamped_> tfs_;
  std::vector<float> ranges_;
  mutable std::mutex mu_;
  std::string status_reply_;
  std::uint64_t written_ = 0, write_errors_ = 0;
  std::string people_topic_;
  hal::Time woken_{};
  std::vector<Timing> timings_;  // under mu_
  std::size_t timings_next_ = 0;
};

}  // namespace

std::unique_ptr<Sink> make_ros2_sink(const Ros2Params& p, const hal::RobotGeometry& geometry, bool fake) {
  try {
    return std::make_unique<Ros2Sink>(p, geometry, fake);
  } catch (const dds::Error& e) {
    throw std::runtime_error(std::string("ros2: ") + e.what());
  }
}

}  // namespace att::daemon
