#include "tools/bench_pointing/experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <stdexcept>

#include "core/gaze/gaze_scheduler.hpp"
#include "drivers/sim/lockstep.hpp"
#include "hal/geometry.hpp"

namespace att::pointing_eval {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad2Deg = 180.0 / kPi;
constexpr double kTargetHeights[4] = {0.0, 0.8, 1.5, 2.0};  // paper VI-A
constexpr double kMinTargetSpacingM = 0.5;                  // paper VI-A
constexpr double kLookHeightM = 1.30;   // the robot looks at the person's upper body
constexpr int kMatchSlackFrames = 15;   // a gesture may be confirmed up to 0.5 s after the action ends
constexpr double kRoomX0 = -1.6, kRoomX1 = 4.6, kRoomY = 2.9, kRoomH = 2.6;

cp::Phase to_phase(sim::GesturePhase p) {
  switch (p) {
    case sim::GesturePhase::kPreparation: return cp::Phase::kPreparation;
    case sim::GesturePhase::kHold: return cp::Phase::kHold;
    case sim::GesturePhase::kRetraction: return cp::Phase::kRetraction;
    default: return cp::Phase::kRest;
  }
}

void add_wall(sim::Scene& s, Eigen::Vector2d a, Eigen::Vector2d b) {
  sim::Box w;
  const Eigen::Vector2d d = b - a;
  w.pose = Eigen::Isometry3d::Identity();
  w.pose.translation() = Eigen::Vector3d(0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y()), kRoomH / 2);
  w.pose.linear() = Eigen::AngleAxisd(std::atan2(d.y(), d.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  w.half_extents_m = Eigen::Vector3d(d.norm() / 2, 0.05, kRoomH / 2);
  w.material.colour = sim::Bgr{205, 215, 215};
  w.material.reflectivity = 0.6f;
  s.boxes.push_back(w);
}

std::vector<sim::TargetSpec> make_targets(std::uint64_t seed) {
  // 20 targets, five per height, in front of and beside the person standing at (2, 0)
  // facing the robot, >= 0.5 m apart, not at the robot.
  std::mt19937_64 rng(seed * 7349 + 17);
  std::uniform_real_distribution<double> ux(kRoomX0 + 0.3, kRoomX1 - 1.0), uy(-kRoomY + 0.2, kRoomY - 0.2);
  const Eigen::Vector2d person(2.0, 0.0);
  std::vector<sim::TargetSpec> t;
  for (int h = 0; h < 4; ++h)
    for (int k = 0; k < 5; ++k) {
      for (int tries = 0; tries < 10000; ++tries) {
        const Eigen::Vector3d p(ux(rng), uy(rng), kTargetHeights[h]);
        const Eigen::Vector2d d = p.head<2>() - person;
        if (d.norm() < 0.9 || p.head<2>().norm() < 0.8) continue;
        const double ang = std::acos(std::clamp(d.normalized().dot(Eigen::Vector2d(-1, 0)), -1.0, 1.0));
        if (ang > 110 * kPi / 180) continue;  // not behind the person
        bool ok = true;
        for (const auto& q : t) ok = ok && (q.position_m - p).norm() >= kMinTargetSpacingM;
        if (!ok) continue;
        char name[16];
        std::snprintf(name, sizeof name, "t%02d_%d", static_cast<int>(kTargetHeights[h] * 10), k);
        t.push_back({name, p});
        break;
      }
    }
  return t;
}

}  // namespace

sim::SensorProfiles sensors_for(const std::string& tof, double tof_amplitude_min) {
  sim::SensorProfiles s;
  if (tof == "sr4000") s.tof = sim::tof_profile_sr4000();
  else if (tof == "modern") s.tof = sim::tof_profile_modern();
  else throw std::invalid_argument("unknown --tof '" + tof + "' (sr4000|modern)");
  if (tof_amplitude_min >= 0) s.tof.amplitude_min = tof_amplitude_min;
  return s;
}

sim::Scenario make_scenario(const ExperimentOptions& o, int i) {
  sim::Scenario sc;
  sc.name = "pointing_experiment_p" + std::to_string(i);
  sc.seed = o.seed * 1000 + static_cast<std::uint64_t>(i);
  add_wall(sc.room, {kRoomX0, -kRoomY}, {kRoomX1, -kRoomY});
  add_wall(sc.room, {kRoomX1, -kRoomY}, {kRoomX1, kRoomY});
  add_wall(sc.room, {kRoomX1, kRoomY}, {kRoomX0, kRoomY});
  add_wall(sc.room, {kRoomX0, kRoomY}, {kRoomX0, -kRoomY});
  sc.targets = make_targets(o.seed);

  std::mt19937_64 rng(o.seed * 104729 + static_cast<std::uint64_t>(i) * 7919 + 3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  sim::PersonSpec p;
  p.name = "person" + std::to_string(i);
  // Builds: heights 1.55-1.95 m spread over the persons, shoulders and girth with them.
  p.height_m = 1.55 + 0.40 * static_cast<double>((i * 7) % 16) / 15.0;
  p.shoulder_width_m = 0.36 + 0.12 * u(rng);
  p.girth_scale = 0.85 + 0.40 * u(rng);
  p.right_handed = (i % 6) != 4;
  p.shirt = sim::Bgr{static_cast<std::uint8_t>(40 + 150 * u(rng)), static_cast<std::uint8_t>(40 + 150 * u(rng)),
                     static_cast<std::uint8_t>(40 + 150 * u(rng))};
  p.clothing_reflectivity = static_cast<float>(0.35 + 0.3 * u(rng));
  p.pointing_error_deg = 5.0;
  const double d = o.distance_min_m + (o.distance_max_m - o.distance_min_m) * u(rng);
  p.start_m = Eigen::Vector2d(d, 0.0);
  double yaw = kPi;
  if (o.faces_away) yaw += (u(rng) < 0.5 ? -1 : 1) * (45 + 25 * u(rng)) * kPi / 180;
  p.start_yaw_rad = yaw;
  // 24 gestures: every target once, some twice, shuffled, no immediate repeats.
  std::vector<int> order;
  const int nt = static_cast<int>(sc.targets.size());
  for (int k = 0; k < o.gestures_per_person; ++k) order.push_back(k % nt);
  for (int tries = 0; tries < 1000; ++tries) {
    std::shuffle(order.begin(), order.end(), rng);
    bool ok = true;
    for (std::size_t k = 1; k < order.size(); ++k) ok = ok && order[k] != order[k - 1];
    if (ok) break;
  }
  sim::Action st;
  st.kind = sim::Action::Kind::kStand;
  st.duration_s = 1.2;
  p.script.push_back(st);
  double dur = 1.2;
  for (int k : order) {
    sim::Action pt;
    pt.kind = sim::Action::Kind::kPoint;
    pt.target = sc.targets[static_cast<std::size_t>(k)].name;
    p.script.push_back(pt);
    st.duration_s = 0.5 + 0.6 * u(rng);
    p.script.push_back(st);
    dur += 5.0 + st.duration_s;  // point actions last at most 4.9 s (drawn per person)
  }
  sc.people.push_back(p);
  if (o.second_person) {
    sim::PersonSpec b;
    b.name = "bystander";
    b.height_m = 1.70;
    b.start_m = Eigen::Vector2d(d + 0.4, (i % 2 ? 1 : -1) * 0.85);
    b.start_yaw_rad = kPi;
    sim::Action s2;
    s2.kind = sim::Action::Kind::kStand;
    s2.duration_s = dur + 2;
    b.script.push_back(s2);
    sc.people.push_back(b);
  }
  sc.duration_s = dur + 2.0;
  return sc;
}

namespace {

class Visitor : public sim::LockstepVisitor {
 public:
  Visitor(const sim::World& w, sim::Lockstep& ls, cp::PointingPipeline& pp, PersonRun& run, int who,
          const std::function<void(const cp::PointingPipeline&, int, const FrameRecord&)>& dbg, bool gaze)
      : w_(w), ls_(ls), pp_(pp), run_(run), who_(who), dbg_(dbg) {
    if (gaze) {
      core::gaze::GazeParams gp;
      const sim::TofProfile& tp = w.sensors().tof;
      gp.tof_hfov_rad = tp.hfov_deg * kPi / 180;
      gp.tof_vfov_rad = tp.vfov_deg * kPi / 180;
      gaze_.emplace(gp, w.geometry());
    }
    const hal::Time t0 = w.stamp_at(0);
    odom_T_world_ = hal::odom_to_base(w.odometry(t0, 0)) * w.base_pose(t0).inverse();
    for (const auto& t : w.scenario().targets) run_.targets.push_back({t.name, odom_T_world_ * t.position_m});
    pp_.set_targets(run_.targets);
    for (const auto& a : w.scenario().people[static_cast<std::size_t>(who)].script)
      points_ += a.kind == sim::Action::Kind::kPoint ? 1 : 0;
  }

  void on_tof(const hal::TofFrame& f) override {
    const double t = w_.sim_seconds(f.header.stamp);
    if (gaze_) {
      steer_gaze(f.header.stamp);
    } else if (!commanded_) {
      // Look at the person's upper body (gaze control is not part of this experiment).
      const auto& ps = w_.scenario().people[static_cast<std::size_t>(who_)];
      const Eigen::Isometry3d cam = w_.geometry().base_to_tof_optical({0, 0, 0});
      const Eigen::Vector3d target = w_.base_pose(f.header.stamp).inverse() * Eigen::Vector3d(ps.start_m.x(), ps.start_m.y(), kLookHeightM);
      hal::JointCommand c;
      c.target_rad = {0.0, std::atan2(target.y(), target.x()),
                      std::atan2(cam.translation().z() - target.z(), target.head<2>().norm())};
      ls_.head().command(c);
      commanded_ = true;
    }
    const Eigen::Isometry3d odom_T_optical =
        hal::odom_to_base(w_.odometry(f.header.stamp, 0)) * w_.geometry().base_to_tof_optical(ls_.head().positions());
    const auto c0 = std::chrono::steady_clock::now();
    pp_.process(f, odom_T_optical);
    ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
    FrameRecord r;
    r.t_s = t;
    r.obs = pp_.last().observation;
    r.head_valid = pp_.last().head.valid;
    r.from_face = pp_.last().head.from_face;
    const sim::GroundTruth gt = w_.ground_truth(f.header.stamp);
    for (const auto& p : gt.persons) {
      if (p.id != who_ && p.name != w_.scenario().people[static_cast<std::size_t>(who_)].name) continue;
      r.truth = p.phase;
      r.eye = odom_T_world_ * p.eye_m;
      r.elbow = odom_T_world_ * p.elbow_m;
      r.hand = odom_T_world_ * p.hand_m;
      r.head_truth = odom_T_world_ * p.head_m;
      r.fingertip = odom_T_world_ * p.fingertip_m;
      r.shoulder = odom_T_world_ * p.shoulder_m;
      const Eigen::Isometry3d optical_T_odom = odom_T_optical.inverse();
      auto in_view = [&](const Eigen::Vector3d& q_odom) {
        const Eigen::Vector3d q = optical_T_odom * q_odom;
        if (q.z() <= 0.05) return false;
        const double u = f.intrinsics.fx * q.x() / q.z() + f.intrinsics.cx;
        const double v = f.intrinsics.fy * q.y() / q.z() + f.intrinsics.cy;
        return u >= 0 && v >= 0 && u < f.intrinsics.width && v < f.intrinsics.height;
      };
      r.hand_in_view = in_view(r.hand);
      r.fingertip_in_view = in_view(r.fingertip);
      r.elbow_in_view = in_view(r.elbow);
      for (std::size_t k = 0; k < run_.targets.size(); ++k)
        if (!p.pointed_target.empty() && run_.targets[k].name == p.pointed_target) r.truth_target = static_cast<int>(k);
      break;
    }
    if (r.truth_target < 0 && r.truth != sim::GesturePhase::kNone) r.truth = sim::GesturePhase::kNone;
    if (prev_active_ && r.truth == sim::GesturePhase::kNone) ++finished_;
    prev_active_ = r.truth != sim::GesturePhase::kNone;
    run_.frames.push_back(r);
    if (dbg_) dbg_(pp_, static_cast<int>(run_.frames.size()) - 1, run_.frames.back());
    if (finished_ >= points_ && r.truth == sim::GesturePhase::kNone) ++tail_;
  }
  bool keep_running(hal::Time) override { return tail_ < 20; }
  double mean_ms() const { return run_.frames.empty() ? 0 : ms_ / static_cast<double>(run_.frames.size()); }

 private:
  // The daemon's gaze (gaze_loop + the gesture thread's focus): the person is a verified
  // track at its true floor position with its true head height as the face height; while
  // the pipeline's last frame had an arm, the focus keeps that head and hand in view for
  // 1 s (kGestureFocusHold). The command acts from the next frame on.
  void steer_gaze(hal::Time stamp) {
    const sim::GroundTruth gt = w_.ground_truth(stamp);
    const Eigen::Isometry3d odom_T_base = hal::odom_to_base(w_.odometry(stamp, 0));
    const Eigen::Isometry3d base_T_world = w_.base_pose(stamp).inverse();
    core::people::Tracks tracks;
    for (const auto& p : gt.persons) {
      if (!p.present) continue;
      core::people::Track tr;
      tr.id = static_cast<std::uint32_t>(p.id + 1);
      tr.state = core::people::TrackState::kVerified;
      tr.stamp = stamp;
      tr.verifications = 3;
      tr.times_viewed = 1;
      const Eigen::Vector3d pb = base_T_world * p.position_m;
      tr.position_base_m = pb.head<2>();
      tr.position_odom_m = (odom_T_base * pb).head<2>();
      tr.face_height_m = p.head_m.z();
      tracks.push_back(tr);
    }
    const cp::FrameResult& last = pp_.last();
    if (last.arm_ok && last.observation.features.valid) {
      const Eigen::Isometry3d base_T_odom = odom_T_base.inverse();
      gaze_->attend_gesture(base_T_odom * last.observation.head_m, base_T_odom * last.observation.hand_m,
                            stamp + std::chrono::milliseconds(1000));
    }
    const core::gaze::GazeDecision d = gaze_->update(stamp, tracks, ls_.head().positions(), odom_T_base);
    ls_.head().command(d.command);
  }

  const sim::World& w_;
  sim::Lockstep& ls_;
  cp::PointingPipeline& pp_;
  PersonRun& run_;
  int who_;
  const std::function<void(const cp::PointingPipeline&, int, const FrameRecord&)>& dbg_;
  Eigen::Isometry3d odom_T_world_;
  std::optional<core::gaze::GazeScheduler> gaze_;
  bool commanded_ = false, prev_active_ = false;
  int points_ = 0, finished_ = 0, tail_ = 0;
  double ms_ = 0;
};

void index_gestures(PersonRun& run) {
  const int n = static_cast<int>(run.frames.size());
  int k = 0;
  while (k < n) {
    if (run.frames[static_cast<std::size_t>(k)].truth == sim::GesturePhase::kNone) {
      ++k;
      continue;
    }
    TruthGesture g;
    g.begin = k;
    g.target = run.frames[static_cast<std::size_t>(k)].truth_target;
    g.hold_begin = g.hold_end = -1;
    while (k < n && run.frames[static_cast<std::size_t>(k)].truth != sim::GesturePhase::kNone &&
           run.frames[static_cast<std::size_t>(k)].truth_target == g.target) {
      if (run.frames[static_cast<std::size_t>(k)].truth == sim::GesturePhase::kHold) {
        if (g.hold_begin < 0) g.hold_begin = k;
        g.hold_end = k + 1;
      }
      ++k;
    }
    g.end = k;
    if (g.hold_begin < 0) g.hold_begin = g.hold_end = g.begin;
    run.gestures.push_back(g);
  }
}

}  // namespace

PersonRun run_scenario(const sim::Scenario& sc, const ExperimentOptions& o, const cp::PointingParams& params,
                       int person_index, const DebugFrameFn& debug_frame) {
  sim::World world(sc, hal::RobotGeometry{}, sensors_for(o.tof, o.tof_amplitude_min));
  sim::LockstepOptions lo;
  lo.laser_low = lo.laser_high = lo.colour = lo.odometry = lo.joints = false;
  lo.tof = true;
  sim::Lockstep ls(world, lo);
  cp::PointingPipeline pp(params, cp::PhaseHmm::default_model(), cp::default_cascades());
  PersonRun run;
  run.person = person_index;
  run.name = sc.people.empty() ? "" : sc.people[0].name;
  Visitor v(world, ls, pp, run, 0, debug_frame, o.gaze);
  ls.run(v);
  run.face_detector_runs = pp.face_detector_runs();
  run.pipeline_ms_mean = v.mean_ms();
  index_gestures(run);
  return run;
}

std::vector<PersonRun> run_experiment(const ExperimentOptions& o, const cp::PointingParams& params,
                                      const std::function<void(const cp::PointingPipeline&, int, int)>& debug) {
  std::vector<PersonRun> runs;
  std::vector<sim::Scenario> scs;
  if (!o.scenario_file.empty()) {
    const sim::Scenario base = sim::load_scenario(o.scenario_file);
    // One run per person in the file (the others stay in the scene as bystanders).
    for (std::size_t k = 0; k < base.people.size(); ++k) {
      sim::Scenario sc = base;
      std::rotate(sc.people.begin(), sc.people.begin() + static_cast<std::ptrdiff_t>(k), sc.people.end());
      scs.push_back(sc);
    }
  } else {
    for (int i = o.first_person; i < o.persons; ++i) scs.push_back(make_scenario(o, i));
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < scs.size(); ++k) {
    const int idx = o.scenario_file.empty() ? o.first_person + static_cast<int>(k) : static_cast<int>(k);
    DebugFrameFn dbg;
    if (debug) dbg = [&](const cp::PointingPipeline& pp, int f, const FrameRecord&) { debug(pp, idx, f); };
    runs.push_back(run_scenario(scs[k], o, params, idx, dbg));
    if (o.verbose) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "pointing: person %zu/%zu (%s): %zu frames, %zu gestures, pipeline %.2f ms/frame, %.0f s elapsed\n",
                   k + 1, scs.size(), runs.back().name.c_str(), runs.back().frames.size(), runs.back().gestures.size(),
                   runs.back().pipeline_ms_mean, el);
    }
  }
  return runs;
}

namespace {
constexpr char kRunsMagic[16] = "att-pt-runs-v3";
constexpr char kRunsMagicV1[16] = "att-pt-runs-v1";  // without the border / in-view / cut flags
template <class T>
void put(std::FILE* f, const T& v) {
  std::fwrite(&v, sizeof v, 1, f);
}
void put_v3(std::FILE* f, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) put(f, v[k]);
}
void put_str(std::FILE* f, const std::string& s) {
  put(f, static_cast<std::uint32_t>(s.size()));
  std::fwrite(s.data(), 1, s.size(), f);
}
struct Reader {
  std::FILE* f;
  const std::string& path;
  template <class T>
  T get() {
    T v{};
    if (std::fread(&v, sizeof v, 1, f) != 1) throw std::runtime_error("runs cache '" + path + "': truncated");
    return v;
  }
  Eigen::Vector3d v3() {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = get<double>();
    return v;
  }
  std::string str() {
    const auto n = get<std::uint32_t>();
    if (n > 4096) throw std::runtime_error("runs cache '" + path + "': corrupt string");
    std::string s(n, '\0');
    if (n && std::fread(s.data(), 1, n, f) != n) throw std::runtime_error("runs cache '" + path + "': truncated");
    return s;
  }
};
}  // namespace

void save_runs(const std::string& path, const std::vector<PersonRun>& runs) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write runs cache '" + path + "'");
  std::fwrite(kRunsMagic, 1, sizeof kRunsMagic, f);
  put(f, static_cast<std::uint32_t>(runs.size()));
  for (const auto& r : runs) {
    put(f, r.person);
    put_str(f, r.name);
    put(f, r.face_detector_runs);
    put(f, r.pipeline_ms_mean);
    put(f, static_cast<std::uint32_t>(r.targets.size()));
    for (const auto& t : r.targets) {
      put_str(f, t.name);
      put_v3(f, t.position_m);
    }
    put(f, static_cast<std::uint32_t>(r.frames.size()));
    for (const auto& fr : r.frames) {
      put(f, fr.t_s);
      put(f, static_cast<std::int64_t>(fr.obs.stamp.time_since_epoch().count()));
      put(f, fr.obs.seq);
      put(f, fr.obs.features.r_m);
      put(f, fr.obs.features.phi_rad);
      put(f, fr.obs.features.v_m_s);
      put(f, static_cast<std::uint8_t>(fr.obs.features.valid));
      for (const auto* v : {&fr.obs.head_m, &fr.obs.shoulder_m, &fr.obs.elbow_m, &fr.obs.hand_m}) put_v3(f, *v);
      put(f, static_cast<std::uint8_t>(fr.head_valid));
      put(f, static_cast<std::uint8_t>(fr.from_face));
      put(f, static_cast<std::int32_t>(fr.truth));
      put(f, static_cast<std::int32_t>(fr.truth_target));
      for (const auto* v : {&fr.eye, &fr.elbow, &fr.hand, &fr.head_truth, &fr.fingertip, &fr.shoulder}) put_v3(f, *v);
      put(f, static_cast<std::uint8_t>(fr.obs.hand_at_border));
      put(f, static_cast<std::int32_t>(fr.obs.arm_border_points));
      put(f, static_cast<std::uint8_t>((fr.hand_in_view ? 1 : 0) | (fr.fingertip_in_view ? 2 : 0) | (fr.elbow_in_view ? 4 : 0) |
                                       (fr.obs.hand_cut ? 8 : 0)));
    }
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write runs cache '" + path + "'");
}

std::vector<PersonRun> load_runs(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot read runs cache '" + path + "'");
  std::vector<PersonRun> runs;
  try {
    Reader rd{f, path};
    char magic[sizeof kRunsMagic];
    if (std::fread(magic, 1, sizeof magic, f) != sizeof magic ||
        (std::string(magic) != kRunsMagic && std::string(magic) != kRunsMagicV1))
      throw std::runtime_error("runs cache '" + path + "': not a " + kRunsMagic + " file");
    const bool v2 = std::string(magic) == kRunsMagic;
    const auto nr = rd.get<std::uint32_t>();
    for (std::uint32_t q = 0; q < nr; ++q) {
      PersonRun r;
      r.person = rd.get<int>();
      r.name = rd.str();
      r.face_detector_runs = rd.get<long>();
      r.pipeline_ms_mean = rd.get<double>();
      const auto nt = rd.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nt; ++k) {
        cp::Target t;
        t.name = rd.str();
        t.position_m = rd.v3();
        r.targets.push_back(t);
      }
      const auto nf = rd.get<std::uint32_t>();
      r.frames.resize(nf);
      for (auto& fr : r.frames) {
        fr.t_s = rd.get<double>();
        fr.obs.stamp = hal::Time(hal::Clock::duration(rd.get<std::int64_t>()));
        fr.obs.seq = rd.get<std::uint64_t>();
        fr.obs.features.r_m = rd.get<double>();
        fr.obs.features.phi_rad = rd.get<double>();
        fr.obs.features.v_m_s = rd.get<double>();
        fr.obs.features.valid = rd.get<std::uint8_t>() != 0;
        for (auto* v : {&fr.obs.head_m, &fr.obs.shoulder_m, &fr.obs.elbow_m, &fr.obs.hand_m}) *v = rd.v3();
        fr.head_valid = rd.get<std::uint8_t>() != 0;
        fr.from_face = rd.get<std::uint8_t>() != 0;
        fr.truth = static_cast<sim::GesturePhase>(rd.get<std::int32_t>());
        fr.truth_target = rd.get<std::int32_t>();
        for (auto* v : {&fr.eye, &fr.elbow, &fr.hand, &fr.head_truth, &fr.fingertip, &fr.shoulder}) *v = rd.v3();
        if (v2) {
          fr.obs.hand_at_border = rd.get<std::uint8_t>() != 0;
          fr.obs.arm_border_points = rd.get<std::int32_t>();
          const auto iv = rd.get<std::uint8_t>();
          fr.hand_in_view = (iv & 1) != 0;
          fr.fingertip_in_view = (iv & 2) != 0;
          fr.elbow_in_view = (iv & 4) != 0;
          fr.obs.hand_cut = (iv & 8) != 0;
        }
      }
      index_gestures(r);
      runs.push_back(std::move(r));
    }
  } catch (...) {
    std::fclose(f);
    throw;
  }
  std::fclose(f);
  return runs;
}

std::vector<cp::LabelledSequence> training_data(const std::vector<PersonRun>& runs, double still_speed_m_s) {
  std::vector<cp::LabelledSequence> out;
  for (const auto& r : runs) {
    cp::LabelledSequence s;
    for (const auto& f : r.frames) {
      s.features.push_back(f.obs.features);
      s.labels.push_back(to_phase(f.truth));
    }
    if (still_speed_m_s > 0) {
      const std::size_t n = r.frames.size();
      // True hand speed, central difference over +-1 frame.
      auto speed = [&](std::size_t k) {
        const std::size_t a = k > 0 ? k - 1 : k, b = k + 1 < n ? k + 1 : k;
        const double dt = r.frames[b].t_s - r.frames[a].t_s;
        return dt > 0 ? (r.frames[b].hand - r.frames[a].hand).norm() / dt : 0.0;
      };
      auto still = [&](std::size_t k) { return speed(k) < still_speed_m_s; };
      std::size_t a = 0;
      while (a < n) {
        std::size_t b = a;
        while (b < n && s.labels[b] == s.labels[a]) ++b;
        const cp::Phase p = s.labels[a];
        if (p == cp::Phase::kPreparation || p == cp::Phase::kRetraction) {
          const cp::Phase head = p == cp::Phase::kPreparation ? cp::Phase::kRest : cp::Phase::kHold;
          const cp::Phase tail = p == cp::Phase::kPreparation ? cp::Phase::kHold : cp::Phase::kRest;
          std::size_t i = a, j = b;
          while (i < j && still(i)) s.labels[i++] = head;
          while (j > i && still(j - 1)) s.labels[--j] = tail;
          if (i == j)  // no motion at all (should not happen): keep the simulator's labels
            for (std::size_t k = a; k < b; ++k) s.labels[k] = p;
        }
        a = b;
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Detection> replay(const PersonRun& run, const cp::PointingParams& params, const cp::PhaseHmm& model,
                              std::vector<std::uint8_t>* hold_frames) {
  cp::GestureDetector det(params.phase, params.target, model);
  std::vector<Detection> out;
  if (hold_frames) hold_frames->assign(run.frames.size(), 0);
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    if (auto g = det.update(run.frames[k].obs, run.targets)) out.push_back({static_cast<int>(k), *g});
    if (hold_frames) (*hold_frames)[k] = det.phase() == cp::Phase::kHold ? 1 : 0;
  }
  return out;
}

namespace {
void mean_sd(const std::vector<double>& v, double& m, double& sd) {
  m = sd = 0;
  if (v.empty()) return;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double x : v) sd += (x - m) * (x - m);
  sd = v.size() > 1 ? std::sqrt(sd / static_cast<double>(v.size() - 1)) : 0;
}
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kRad2Deg;
}
}  // namespace

namespace {
// Distance of p from the polyline a-b-c-d and its position along it (0 at a, 1 at b, ...).
void polyline_distance(const Eigen::Vector3d& p, const std::array<Eigen::Vector3d, 4>& q, double& dist, double& along) {
  dist = 1e9;
  along = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d s = q[static_cast<std::size_t>(k) + 1] - q[static_cast<std::size_t>(k)];
    const double l2 = std::max(1e-9, s.squaredNorm());
    const double t = std::clamp((p - q[static_cast<std::size_t>(k)]).dot(s) / l2, 0.0, 1.0);
    const double dd = (q[static_cast<std::size_t>(k)] + t * s - p).norm();
    if (dd < dist) {
      dist = dd;
      along = k + t;
    }
  }
}

GestureDetail detail(const PersonRun& run, const TruthGesture& tg, const Detection& det, int index, double eh_deg,
                     double el_deg) {
  GestureDetail d;
  d.person = run.person;
  d.truth_index = index;
  d.frame = det.frame;
  const FrameRecord& fr = run.frames[static_cast<std::size_t>(det.frame)];
  const cp::Target& T = run.targets[static_cast<std::size_t>(tg.target)];
  d.target = T.name;
  d.target_distance_m = (T.position_m - fr.eye).norm();
  // Facing: the simulated person stands facing the robot (odom origin; --faces-away
  // turns them, not counted here). Not the gaze: people look where they point.
  Eigen::Vector2d facing = -fr.head_truth.head<2>();
  if (facing.norm() < 1e-3) facing = Eigen::Vector2d(-1, 0);
  facing.normalize();
  const Eigen::Vector2d to_t = (T.position_m - fr.eye).head<2>().normalized();
  d.target_azimuth_deg = std::atan2(facing.x() * to_t.y() - facing.y() * to_t.x(), facing.dot(to_t)) * kRad2Deg;
  const Eigen::Vector2d lateral(-facing.y(), facing.x());
  d.across_body = ((fr.shoulder - fr.head_truth).head<2>().dot(lateral)) * (to_t.dot(lateral)) < 0;
  d.eye_hand_perception_deg = eh_deg;
  d.elbow_hand_perception_deg = el_deg;
  const cp::PointingGesture& g = det.g;
  d.head_err_m = (g.head_m - fr.head_truth).norm();
  d.hand_err_m = (g.hand_m - fr.hand).norm();
  d.hand_to_elbow_m = (g.hand_m - fr.elbow).norm();
  polyline_distance(g.hand_m, {fr.shoulder, fr.elbow, fr.hand, fr.fingertip}, d.hand_to_arm_m, d.hand_along_arm);
  d.elbow_err_m = (g.elbow_m - fr.elbow).norm();
  d.true_eye_hand_m = (fr.hand - fr.eye).norm();
  d.est_hand_head_m = (g.hand_m - g.head_m).norm();
  d.est_elbow_head_m = (g.elbow_m - g.head_m).norm();
  // The hold run that was averaged: the frames with an arm up to the report.
  int n = 0, hb = 0, ab = 0, fo = 0, ho = 0, hc = 0;
  for (int k = det.frame; k >= 0 && n < std::max(1, g.hold_frames) && det.frame - k < 200; --k) {
    const FrameRecord& x = run.frames[static_cast<std::size_t>(k)];
    if (!x.obs.features.valid) continue;
    ++n;
    hb += x.obs.hand_at_border ? 1 : 0;
    hc += x.obs.hand_cut ? 1 : 0;
    ab += x.obs.arm_border_points > 0 ? 1 : 0;
    fo += x.fingertip_in_view ? 0 : 1;
    ho += x.hand_in_view ? 0 : 1;
  }
  const double inv = n > 0 ? 1.0 / n : 0;
  d.hand_at_border_rate = hb * inv;
  d.arm_at_border_rate = ab * inv;
  d.fingertip_out_rate = fo * inv;
  d.hand_out_rate = ho * inv;
  d.hand_cut_rate = hc * inv;
  d.category = tail_category(d);
  return d;
}
}  // namespace

std::string tail_category(const GestureDetail& d) {
  if (d.eye_hand_perception_deg <= 15) return "";
  if (d.head_err_m > 0.10) return "head off";
  if (d.fingertip_out_rate >= 0.5) return "hand outside view";
  if (d.hand_at_border_rate >= 0.5) return "hand at border";
  if (d.hand_err_m <= 0.15) return "hand ok";
  if (d.hand_to_elbow_m <= 0.12) return "hand at elbow";
  if (d.hand_to_arm_m <= 0.10) return "hand on own arm";
  return "off the arm";
}

AccuracyResult accuracy(const std::vector<PersonRun>& runs, const cp::PointingParams& params, const cp::PhaseHmm& model) {
  AccuracyResult res;
  std::vector<double> ed[2], et[2], perc[2], st_e[6], st_a[3];
  int hit[2] = {0, 0};
  long frames = 0, head_frames = 0;
  for (const auto& run : runs) {
    const auto dets = replay(run, params, model);
    for (const auto& f : run.frames) {
      ++frames;
      head_frames += f.head_valid ? 1 : 0;
    }
    for (const auto& tg : run.gestures) {
      ++res.truth_gestures;
      const Detection* d = nullptr;
      for (const auto& x : dets)
        if (x.frame >= tg.begin && x.frame < tg.end + kMatchSlackFrames) {
          d = &x;
          break;
        }
      if (d == nullptr || tg.target < 0) {
        ++res.missed;
        continue;
      }
      ++res.gestures;
      const cp::Target& T = run.targets[static_cast<std::size_t>(tg.target)];
      const FrameRecord& fr = run.frames[static_cast<std::size_t>(d->frame)];
      const cp::Ray* rays[2] = {&d->g.eye_hand, &d->g.elbow_hand};
      const cp::TargetMatch* m[2] = {&d->g.eye_hand_target, &d->g.elbow_hand_target};
      std::array<double, 5> pg{};
      pg[0] = (T.position_m - fr.eye).norm();
      for (int k = 0; k < 2; ++k) {
        double dd = 0, aa = 0;
        cp::ray_point_error(*rays[k], T.position_m, dd, aa);
        ed[k].push_back(dd);
        et[k].push_back(aa * kRad2Deg);
        hit[k] += m[k]->name == T.name ? 1 : 0;
        pg[static_cast<std::size_t>(1 + 2 * k)] = dd;
        pg[static_cast<std::size_t>(2 + 2 * k)] = aa * kRad2Deg;
      }
      perc[0].push_back(angle_deg(d->g.eye_hand.direction, fr.hand - fr.eye));
      perc[1].push_back(angle_deg(d->g.elbow_hand.direction, fr.hand - fr.elbow));
      st_e[0].push_back((d->g.head_m - fr.eye).norm());
      st_e[1].push_back((d->g.head_m - fr.head_truth).norm());
      st_e[2].push_back((d->g.hand_m - fr.hand).norm());
      st_e[3].push_back((d->g.hand_m - fr.fingertip).norm());
      st_e[4].push_back((d->g.elbow_m - fr.elbow).norm());
      st_e[5].push_back((d->g.shoulder_m - fr.shoulder).norm());
      st_a[0].push_back(angle_deg(fr.hand - d->g.head_m, fr.hand - fr.eye));
      st_a[1].push_back(angle_deg(d->g.hand_m - fr.eye, fr.hand - fr.eye));
      st_a[2].push_back(angle_deg(fr.hand - d->g.elbow_m, fr.hand - fr.elbow));
      res.per_gesture.push_back(pg);
      res.details.push_back(detail(run, tg, *d, static_cast<int>(&tg - run.gestures.data()), perc[0].back(), perc[1].back()));
    }
  }
  RayStats* st[2] = {&res.eye_hand, &res.elbow_hand};
  for (int k = 0; k < 2; ++k) {
    mean_sd(ed[k], st[k]->e_d_mean_m, st[k]->e_d_sd_m);
    mean_sd(et[k], st[k]->e_theta_mean_deg, st[k]->e_theta_sd_deg);
    double sd = 0;
    mean_sd(perc[k], st[k]->perception_deg, sd);
    st[k]->target_rate = res.gestures > 0 ? static_cast<double>(hit[k]) / res.gestures : 0;
  }
  StageError* se[6] = {&res.stages.head_vs_eye,    &res.stages.head_vs_head_centre, &res.stages.hand_vs_hand,
                        &res.stages.hand_vs_fingertip, &res.stages.elbow_vs_elbow,   &res.stages.shoulder_vs_shoulder};
  for (int k = 0; k < 6; ++k) {
    double sd = 0;
    mean_sd(st_e[k], se[k]->mean_m, sd);
    se[k]->median_m = median(st_e[k]);
    int wrong = 0;
    for (double x : st_e[k]) wrong += x > 0.15 ? 1 : 0;
    se[k]->wrong_rate = st_e[k].empty() ? 0 : static_cast<double>(wrong) / static_cast<double>(st_e[k].size());
  }
  {
    double sd = 0;
    mean_sd(st_a[0], res.stages.eye_hand_deg_head_only, sd);
    mean_sd(st_a[1], res.stages.eye_hand_deg_hand_only, sd);
    mean_sd(st_a[2], res.stages.elbow_hand_deg_elbow_only, sd);
    st[0]->perception_median_deg = median(perc[0]);
    st[1]->perception_median_deg = median(perc[1]);
  }
  res.face_frames_rate = frames > 0 ? static_cast<double>(head_frames) / static_cast<double>(frames) : 0;
  return res;
}

RecognitionResult recognition(const std::vector<PersonRun>& runs, const cp::PointingParams& params,
                              const cp::PhaseHmm& model) {
  RecognitionResult r;
  for (const auto& run : runs) {
    std::vector<std::uint8_t> hold;
    std::vector<double> post(run.frames.size(), 0.0);
    std::vector<Detection> dets;
    {
      cp::GestureDetector det(params.phase, params.target, model);
      hold.assign(run.frames.size(), 0);
      for (std::size_t k = 0; k < run.frames.size(); ++k) {
        if (auto g = det.update(run.frames[k].obs, run.targets)) dets.push_back({static_cast<int>(k), *g});
        hold[k] = det.phase() == cp::Phase::kHold ? 1 : 0;
        post[k] = det.posterior()[static_cast<std::size_t>(cp::Phase::kHold)];
      }
    }
    std::vector<int> used(dets.size(), 0);
    for (std::size_t gi = 0; gi < run.gestures.size(); ++gi) {
      const TruthGesture& tg = run.gestures[gi];
      ++r.test_gestures;
      RecognitionDetail d;
      d.person = run.person;
      d.truth_index = static_cast<int>(gi);
      d.truth_hold_frames = tg.hold_end - tg.hold_begin;
      int run_len = 0, arm = 0, cut = 0, still = 0, nfeat = 0;
      for (int k = tg.begin; k < std::min<int>(tg.end + kMatchSlackFrames, static_cast<int>(run.frames.size())); ++k) {
        run_len = hold[static_cast<std::size_t>(k)] ? run_len + 1 : 0;
        d.hmm_hold_run_max = std::max(d.hmm_hold_run_max, run_len);
        if (hold[static_cast<std::size_t>(k)] && d.first_hmm_hold < 0 && k >= tg.begin) d.first_hmm_hold = k - tg.hold_begin;
      }
      for (int k = tg.hold_begin; k < tg.hold_end; ++k) {
        const auto& o = run.frames[static_cast<std::size_t>(k)].obs;
        const bool h = hold[static_cast<std::size_t>(k)] != 0;
        d.hold_posterior_max = std::max(d.hold_posterior_max, post[static_cast<std::size_t>(k)]);
        d.hmm_hold_frames += h ? 1 : 0;
        if (o.features.valid) {
          ++arm;
          cut += o.hand_cut ? 1 : 0;
          d.hold_arm_frames += h ? 1 : 0;
          d.hold_uncut_frames += h && !o.hand_cut ? 1 : 0;
          d.r_m += o.features.r_m;
          d.phi_deg += o.features.phi_rad * kRad2Deg;
          d.v_m_s += o.features.v_m_s;
          ++nfeat;
          // longest run of uncut arm frames whose hands stay within the spread of the run's first hand
          if (!o.hand_cut) {
            int n = 0;
            for (int j = k; j < tg.hold_end; ++j) {
              const auto& q = run.frames[static_cast<std::size_t>(j)].obs;
              if (!q.features.valid || q.hand_cut) continue;
              if ((q.hand_m - o.hand_m).norm() > params.phase.hold_max_hand_spread_m) break;
              ++n;
            }
            still = std::max(still, n);
          }
        }
      }
      d.max_still_window = still;
      if (d.truth_hold_frames > 0) {
        d.arm_rate = static_cast<double>(arm) / d.truth_hold_frames;
        d.cut_rate = arm ? static_cast<double>(cut) / arm : 0;
      }
      if (nfeat) {
        d.r_m /= nfeat;
        d.phi_deg /= nfeat;
        d.v_m_s /= nfeat;
      }
      int n = 0;
      for (std::size_t k = 0; k < dets.size(); ++k)
        if (dets[k].frame >= tg.begin && dets[k].frame < tg.end + kMatchSlackFrames && !used[k]) {
          if (n == 0) d.detection_delay = dets[k].frame - tg.hold_begin;
          used[k] = 1;
          ++n;
        }
      if (n >= 1) {
        ++r.detected;
        r.false_detections += n - 1;
        d.outcome = "detected";
        r.details.push_back(d);
        continue;
      }
      bool any = false;
      for (int k = tg.hold_begin; k < tg.hold_end; ++k) any = any || hold[static_cast<std::size_t>(k)];
      r.too_short_old += any ? 1 : 0;
      if (d.hold_arm_frames == 0) {
        ++r.missed;
        d.outcome = "missed";
      } else if (d.hold_arm_frames < params.phase.min_hold_frames) {
        ++r.too_short;
        d.outcome = "too short";
      } else {
        ++r.no_ray;
        d.outcome = "no ray";
      }
      r.details.push_back(d);
    }
    for (std::size_t k = 0; k < dets.size(); ++k) r.false_detections += used[k] ? 0 : 1;
  }
  return r;
}

bool write_error_plot(const AccuracyResult& r, const std::string& path) {
  const int W = 1000, H = 460, pw = 440, ph = 340, top = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double xmax = 5.0;
  const double ymax[2] = {2.0, 40.0};
  const char* ylab[2] = {"e_d [m]", "e_theta [deg]"};
  for (int panel = 0; panel < 2; ++panel) {
    const int x0 = 70 + panel * (pw + 80);
    const int y0 = top + ph;
    auto px = [&](double x, double y) {
      return cv::Point(x0 + static_cast<int>(x / xmax * pw), y0 - static_cast<int>(std::min(y, ymax[panel]) / ymax[panel] * ph));
    };
    cv::rectangle(img, cv::Point(x0, top), cv::Point(x0 + pw, y0), cv::Scalar(0, 0, 0), 1);
    for (int k = 0; k <= 5; ++k) {
      const double x = k * xmax / 5, y = k * ymax[panel] / 5;
      char b[32];
      std::snprintf(b, sizeof b, "%.1f", x);
      cv::putText(img, b, px(x, 0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
      std::snprintf(b, sizeof b, panel == 0 ? "%.1f" : "%.0f", y);
      cv::putText(img, b, px(0, y) + cv::Point(-40, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
      cv::line(img, px(0, y), px(xmax, y), cv::Scalar(230, 230, 230), 1);
    }
    cv::putText(img, "distance person - target [m]", cv::Point(x0 + 120, y0 + 40), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
    cv::putText(img, ylab[panel], cv::Point(x0, top - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
    const cv::Scalar col[2] = {cv::Scalar(200, 80, 0), cv::Scalar(0, 0, 200)};  // eye-hand blue, elbow-hand red
    for (int ray = 0; ray < 2; ++ray) {
      const std::size_t idx = static_cast<std::size_t>(1 + 2 * ray + panel);
      for (const auto& g : r.per_gesture) {
        cv::Scalar c = col[ray];
        c = cv::Scalar(255 - (255 - c[0]) * 0.35, 255 - (255 - c[1]) * 0.35, 255 - (255 - c[2]) * 0.35);
        cv::circle(img, px(g[0], g[idx]) + cv::Point(ray * 3, 0), 2, c, -1);
      }
      // Bin means and sd per 0.5 m.
      cv::Point prev(-1, -1);
      for (int b = 0; b < 10; ++b) {
        double s = 0, s2 = 0;
        int n = 0;
        for (const auto& g : r.per_gesture)
          if (g[0] >= b * 0.5 && g[0] < (b + 1) * 0.5) {
            s += g[idx];
            s2 += g[idx] * g[idx];
            ++n;
          }
        if (n < 3) continue;
        const double m = s / n, sd = std::sqrt(std::max(0.0, s2 / n - m * m));
        const double xc = (b + 0.5) * 0.5 + (ray ? 0.04 : -0.04);
        const cv::Point p = px(xc, m);
        cv::line(img, px(xc, std::max(0.0, m - sd)), px(xc, m + sd), col[ray], 1);
        cv::circle(img, p, 4, col[ray], -1);
        if (prev.x >= 0) cv::line(img, prev, p, col[ray], 2);
        prev = p;
      }
    }
    cv::putText(img, "eye-hand", cv::Point(x0 + 10, top + 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, col[0], 1);
    cv::putText(img, "elbow-hand", cv::Point(x0 + 10, top + 38), cv::FONT_HERSHEY_SIMPLEX, 0.45, col[1], 1);
  }
  char title[160];
  std::snprintf(title, sizeof title, "pointing errors vs distance to target (N = %d gestures; dots: gestures, lines: mean +- sd per 0.5 m)",
                r.gestures);
  cv::putText(img, title, cv::Point(20, 22), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  try {
    return cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace att::pointing_eval
