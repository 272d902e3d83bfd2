// daemon_lockstep_events: runs a simulated scenario through the daemon's stages
// (daemon/stages/: tracker, vision, gesture, gaze) on one thread in lockstep with the
// simulator (drivers/sim/lockstep.hpp) and prints every event the stages publish, one
// JSON line each (the socket's event format, docs/protocol.md), on stdout. Deterministic:
// the same config and scenario give the same lines, so two builds of the daemon can be
// compared event for event (`diff`), which the real-time daemon cannot offer.
//
// The stages get the same edges and algorithms as in attentiond (daemon/stages/setup.hpp)
// with the simulator in place of the driver threads: each sample is published into its
// queue and the consuming stage steps once; the tracker steps after every high-laser
// scan (pairs by stamp only: a lone scan never times out), the gaze every
// daemon.gaze_period_ms of simulated time, its command moving the simulated head.
//
// --record FILE.mcap also records every sample the stages get and every event
// (daemon/sinks/record.hpp, the same writer as attentiond --record); --replay FILE.mcap
// feeds the stages from a recording instead of the simulator (drivers/replay/mcap_source.hpp;
// the head commands then move nothing: the recorded joint states are what the stages see).
// Recorded then replayed, a session gives the same events line for line
// (tests/daemon/lockstep_replay_check.cmake).
//
//   daemon_lockstep_events [--config FILE] [--scenario FILE] [--duration S] [--record FILE | --replay FILE]
#include <opencv2/core/utility.hpp>

#include <cstdio>
#include <cstring>
#include <string>

#include "daemon/output.hpp"
#include "daemon/paths.hpp"
#include "daemon/settings.hpp"
#include "daemon/sinks/record.hpp"
#include "daemon/stages/gaze.hpp"
#include "daemon/stages/gesture.hpp"
#include "daemon/stages/setup.hpp"
#include "daemon/stages/tracker.hpp"
#include "daemon/stages/vision.hpp"
#include "drivers/sim/devices.hpp"
#include "drivers/replay/mcap_source.hpp"
#include "drivers/sim/lockstep.hpp"

namespace {

using namespace att;
using namespace att::daemon;
using Tracks = core::people::Tracks;

struct Pipeline : sim::LockstepVisitor, drivers::replay::SampleVisitor {
  const Settings& s;
  sim::Lockstep* ls;  // null: replaying a recording
  Recording* rec = nullptr;
  hal::Time origin;
  Doorbell tracker_bell, gesture_bell, vision_bell;
  SampleQueue<hal::LaserScan> q_low, q_high;
  SampleQueue<hal::Odometry> q_odom;
  SampleQueue<hal::TofFrame> q_tof;
  SampleQueue<hal::ColourImage> q_colour_gesture, q_colour_vision;
  hal::JointHistory joint_history;
  LatestBox<hal::JointStates> joints_for_gaze;
  LatestBox<hal::JointCommand> gaze_command;
  LatestBox<hal::Odometry> odom_for_gaze, odom_for_gesture;
  LatestBox<Tracks> tracks_for_gaze, tracks_for_vision, tracks_for_gesture;
  EventRing<LookAt> look_at_ring{16};
  EventRing<VerifiedTrack> verification_ring{64};
  LatestBox<std::uint32_t> viewed_for_tracker{0};
  LatestBox<GestureFocus> focus_for_gaze;
  Mailbox<std::vector<Target>> targets_for_gesture;
  Mailbox<std::unique_ptr<core::showing::ShowingPipeline>> showing_for_gesture;
  GazeStage::Params gaze_params;
  GestureStage::Params gesture_params;
  VisionStage::Params vision_params;
  OutputStream out;
  SinkPort& sink;
  std::unique_ptr<TrackerStage> tracker;
  std::unique_ptr<GazeStage> gaze;
  std::unique_ptr<GestureStage> gesture;
  std::unique_ptr<VisionStage> vision;
  hal::Time next_gaze{};
  std::uint64_t events = 0;

  static SinkDepths depths(const Settings& s) {
    SinkDepths d;
    d.events = 4096;  // never the limit here: the sink drains after every step
    d.max_laser_beams = static_cast<std::size_t>(s.daemon.queues.max_laser_beams);
    d.max_image_pixels = static_cast<std::size_t>(s.daemon.queues.max_image_pixels);
    return d;
  }

  Pipeline(const Settings& settings, sim::Lockstep* lockstep, const std::vector<Target>& targets, hal::Time t0)
      : s(settings), ls(lockstep), origin(t0),
        q_low("laser_low->tracker", 64, OverflowPolicy::kDropNewest, {}, &tracker_bell),
        q_high("laser_high->tracker", 64, OverflowPolicy::kDropNewest, {}, &tracker_bell),
        q_odom("odometry->tracker", 64, OverflowPolicy::kDropNewest, {}, &tracker_bell),
        q_tof("tof->gesture", 2, OverflowPolicy::kSkipToLatest, {}, &gesture_bell),
        q_colour_gesture("colour->gesture", 2, OverflowPolicy::kSkipToLatest),
        q_colour_vision("colour->vision", 2, OverflowPolicy::kSkipToLatest, {}, &vision_bell),
        out(depths(settings)), sink(out.add_sink("lockstep", topics({Topic::kEvents}))) {
    gaze_params.write(s.gaze);
    gesture_params.write({s.pointing.target.max_distance_m});
    vision_params.write({s.verify_rate_hz});
    tracker = std::make_unique<TrackerStage>(
        TrackerStage::Edges{tracker_bell, &q_low, &q_high, &q_odom, verification_ring, viewed_for_tracker,
                            {&tracks_for_gaze, &tracks_for_vision, &tracks_for_gesture}, nullptr,
                            out.event_source("tracker")},
        tracker_algorithms(s));
    gaze = std::make_unique<GazeStage>(
        GazeStage::Edges{tracks_for_gaze, odom_for_gaze, joints_for_gaze, focus_for_gaze, look_at_ring, gaze_command,
                         viewed_for_tracker},
        gaze_params, core::gaze::GazeScheduler(s.gaze, s.geometry), std::chrono::milliseconds(s.daemon.gaze_period_ms));
    auto pointing = make_pointing(s);
    auto showing = make_showing(s);
    cv::setNumThreads(1);
    GestureStage::Config gc{s.geometry, s.pointing.target.use_eye_hand, s.gaze.default_head_height_m,
                            static_cast<std::size_t>(s.daemon.queues.max_image_pixels), targets, ""};
    gesture = std::make_unique<GestureStage>(
        GestureStage::Edges{gesture_bell, &q_tof, &q_colour_gesture, tracks_for_gesture, odom_for_gesture,
                            joint_history, targets_for_gesture, showing_for_gesture, out.event_source("gesture"),
                            focus_for_gaze},
        gesture_params, std::move(gc), std::move(pointing), std::move(showing));
    vision = std::make_unique<VisionStage>(
        VisionStage::Edges{vision_bell, &q_colour_vision, tracks_for_vision, joint_history, verification_ring},
        vision_params, make_verifier(s), s.geometry);
  }

  void print() {
    sink.drain_events([&](const Event& e) {
      ++events;
      if (rec) rec->event(e);
      std::printf("%s\n", to_json(e, origin).dump().c_str());
    });
  }
  void on_laser(int which, const hal::LaserScan& scan) override {
    if (rec) rec->scan(which == 1, scan);
    auto& q = which == 0 ? q_low : q_high;
    q.acquire() = scan;
    q.publish();
    if (which == 1) {
      tracker->step(hal::Time{});  // "now" before any publish: a lone scan waits for its pair
      print();
    }
  }
  void on_odometry(const hal::Odometry& o) override {
    if (rec) rec->odometry(o);
    odom_for_gaze.write(o);
    odom_for_gesture.write(o);
    q_odom.acquire() = o;
    q_odom.publish();
  }
  void on_joints(const hal::JointStates& js) override {
    if (rec) rec->joints(js);
    joint_history.push(js);
    joints_for_gaze.write(js);
    if (js.header.stamp >= next_gaze) {
      next_gaze = js.header.stamp + std::chrono::milliseconds(s.daemon.gaze_period_ms);
      gaze->step(js.header.stamp);
      if (ls) ls->head().command(gaze_command.latest());
    }
  }
  void on_tof(const hal::TofFrame& f) override {
    if (rec) rec->tof(f);
    q_tof.acquire() = f;
    q_tof.publish();
    gesture->step(f.header.stamp);
    print();
  }
  void on_colour(const hal::ColourImage& c) override {
    if (rec) rec->colour(c);
    q_colour_gesture.acquire() = c;
    q_colour_gesture.publish();
    q_colour_vision.acquire() = c;
    q_colour_vision.publish();
    vision->step(c.header.stamp);
  }
};

int usage(FILE* f, int rc) {
  std::fprintf(f,
               "usage: daemon_lockstep_events [--config FILE] [--scenario FILE] [--duration S]\n"
               "                              [--record FILE.mcap | --replay FILE.mcap]\n"
               "Runs the scenario through the daemon's stages in lockstep with the simulator and prints\n"
               "every event as a JSON line on stdout (progress on stderr). Defaults: the fake config\n"
               "(config/attentiond-fake.yaml) and its scenario, for the scenario's duration.\n"
               "  --record FILE   also record the samples and events into FILE (MCAP, as attentiond --record)\n"
               "  --replay FILE   feed the stages from FILE instead of the simulator (targets and t = 0 from\n"
               "                  the recording unless the config names targets); prints the replay speed\n");
  return rc;
}

// --replay: the stages fed from a recording, as fast as they go.
int replay_file(const Settings& s, const std::string& cfg, const std::string& file, double duration) {
  drivers::replay::McapOptions mo;
  for (std::size_t i = 0; i < mo.topics.size(); ++i) mo.topics[i] = s.replay.topics[i];
  drivers::replay::McapSource src(file, mo);
  std::vector<Target> targets = s.targets;
  if (targets.empty()) {
    const std::string t = src.recorded("targets");
    if (!t.empty()) {
      for (const auto& x : nlohmann::json::parse(t)) {
        const auto& p = x.at("position_m");
        targets.push_back({x.at("name").get<std::string>(), Eigen::Vector3d(p.at(0), p.at(1), p.at(2))});
      }
    }
  }
  const std::string o = src.recorded("origin_ns");
  const hal::Time origin(std::chrono::nanoseconds(o.empty() ? 0 : std::stoll(o)));
  Pipeline p(s, nullptr, targets, origin);
  std::fprintf(stderr, "daemon_lockstep_events: replaying %s on %s\n", file.c_str(), cfg.c_str());
  hal::Time first{}, last{};
  struct Counting : drivers::replay::SampleVisitor {
    Pipeline& p;
    hal::Time& first;
    hal::Time& last;
    std::uint64_t n = 0;
    Counting(Pipeline& pp, hal::Time& f, hal::Time& l) : p(pp), first(f), last(l) {}
    void seen(hal::Time t) {
      if (n++ == 0) first = t;
      last = std::max(last, t);
    }
    void on_laser(int w, const hal::LaserScan& x) override { seen(x.header.stamp), p.on_laser(w, x); }
    void on_tof(const hal::TofFrame& x) override { seen(x.header.stamp), p.on_tof(x); }
    void on_colour(const hal::ColourImage& x) override { seen(x.header.stamp), p.on_colour(x); }
    void on_odometry(const hal::Odometry& x) override { seen(x.header.stamp), p.on_odometry(x); }
    void on_joints(const hal::JointStates& x) override { seen(x.header.stamp), p.on_joints(x); }
  } c(p, first, last);
  const auto wall0 = std::chrono::steady_clock::now();
  const auto scan = src.run(c, [&] { return duration <= 0 || hal::to_seconds(last - first) < duration; });
  p.print();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double span = hal::to_seconds(last - first);
  std::fprintf(stderr,
               "daemon_lockstep_events: %llu samples, %llu events, %.1f s recorded replayed in %.1f s wall (%.1fx real "
               "time)%s%s; %llu undecodable\n",
               static_cast<unsigned long long>(c.n), static_cast<unsigned long long>(p.events), span, wall,
               wall > 0 ? span / wall : 0.0, scan.complete ? "" : "; file cut short: ",
               scan.complete ? "" : scan.reason.c_str(), static_cast<unsigned long long>(src.errors()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config = "config/attentiond-fake.yaml", scenario, record, replay;
  double duration = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "daemon_lockstep_events: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") return usage(stdout, 0);
    if (a == "--config") config = value();
    else if (a == "--scenario") scenario = value();
    else if (a == "--duration") duration = std::atof(value().c_str());
    else if (a == "--record") record = value();
    else if (a == "--replay") replay = value();
    else {
      std::fprintf(stderr, "daemon_lockstep_events: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  try {
    const std::string cfg = find_data(config).empty() ? config : find_data(config);
    Settings s = load_settings(cfg);
    if (!replay.empty()) return replay_file(s, cfg, replay, duration);
    const std::string rel = scenario.empty() ? s.scenario : scenario;
    const std::string path = find_data(rel).empty() ? rel : find_data(rel);
    sim::Scenario sc = sim::load_scenario(path);
    for (const std::string& d : data_dirs()) {
      sc.texture_dirs.push_back(d + "/config/objects");
      sc.texture_dirs.push_back(d + "/objects");
    }
    config::Reader sr(s.sim_sensors, s.file, "sim.sensors");
    sim::World world(sc, s.geometry, sim::read_sensor_profiles(sr));
    std::vector<Target> targets = s.targets;
    if (targets.empty() && s.targets_from_scenario) {
      for (const auto& t : world.scenario().targets) targets.push_back({t.name, t.position_m});
    }
    sim::LockstepOptions lo;
    lo.duration_s = duration;
    sim::Lockstep ls(world, lo);
    Pipeline p(s, &ls, targets, world.stamp_at(0));
    std::unique_ptr<Recording> rec;
    if (!record.empty()) {
      RecordingInfo info = recording_info(s);
      info.mode = "lockstep";
      info.origin = world.stamp_at(0);
      info.targets = nlohmann::json::array();
      for (const auto& t : targets)
        info.targets.push_back({{"name", t.name}, {"position_m", {t.position_m.x(), t.position_m.y(), t.position_m.z()}}});
      RecordParams rp = s.record;
      rec = std::make_unique<Recording>(record, rp, info);
      p.rec = rec.get();
    }
    std::fprintf(stderr, "daemon_lockstep_events: %s on %s\n", path.c_str(), cfg.c_str());
    const std::uint64_t n = ls.run(p);
    p.print();
    if (rec) {
      rec->close();
      if (rec->failed()) throw std::runtime_error("recording " + record + ": " + rec->error());
      std::fprintf(stderr, "daemon_lockstep_events: recorded %llu messages, %llu bytes into %s\n",
                   static_cast<unsigned long long>(rec->written()), static_cast<unsigned long long>(rec->bytes()),
                   record.c_str());
    }
    std::fprintf(stderr, "daemon_lockstep_events: %llu samples, %llu events, %.1f s simulated\n",
                 static_cast<unsigned long long>(n), static_cast<unsigned long long>(p.events), ls.now_s());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daemon_lockstep_events: %s\n", e.what());
    return 1;
  }
  return 0;
}
