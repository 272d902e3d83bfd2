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
//   daemon_lockstep_events [--config FILE] [--scenario FILE] [--duration S]
#include <opencv2/core/utility.hpp>

#include <cstdio>
#include <cstring>
#include <string>

#include "daemon/output.hpp"
#include "daemon/paths.hpp"
#include "daemon/settings.hpp"
#include "daemon/stages/gaze.hpp"
#include "daemon/stages/gesture.hpp"
#include "daemon/stages/setup.hpp"
#include "daemon/stages/tracker.hpp"
#include "daemon/stages/vision.hpp"
#include "drivers/sim/devices.hpp"
#include "drivers/sim/lockstep.hpp"

namespace {

using namespace att;
using namespace att::daemon;
using Tracks = core::people::Tracks;

struct Pipeline : sim::LockstepVisitor {
  const Settings& s;
  sim::Lockstep& ls;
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

  Pipeline(const Settings& settings, sim::Lockstep& lockstep, const std::vector<Target>& targets, hal::Time t0)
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
      std::printf("%s\n", to_json(e, origin).dump().c_str());
    });
  }
  void on_laser(int which, const hal::LaserScan& scan) override {
    auto& q = which == 0 ? q_low : q_high;
    q.acquire() = scan;
    q.publish();
    if (which == 1) {
      tracker->step(hal::Time{});  // "now" before any publish: a lone scan waits for its pair
      print();
    }
  }
  void on_odometry(const hal::Odometry& o) override {
    odom_for_gaze.write(o);
    odom_for_gesture.write(o);
    q_odom.acquire() = o;
    q_odom.publish();
  }
  void on_joints(const hal::JointStates& js) override {
    joint_history.push(js);
    joints_for_gaze.write(js);
    if (js.header.stamp >= next_gaze) {
      next_gaze = js.header.stamp + std::chrono::milliseconds(s.daemon.gaze_period_ms);
      gaze->step(js.header.stamp);
      ls.head().command(gaze_command.latest());
    }
  }
  void on_tof(const hal::TofFrame& f) override {
    q_tof.acquire() = f;
    q_tof.publish();
    gesture->step(f.header.stamp);
    print();
  }
  void on_colour(const hal::ColourImage& c) override {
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
               "Runs the scenario through the daemon's stages in lockstep with the simulator and prints\n"
               "every event as a JSON line on stdout (progress on stderr). Defaults: the fake config\n"
               "(config/attentiond-fake.yaml) and its scenario, for the scenario's duration.\n");
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config = "config/attentiond-fake.yaml", scenario;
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
    else {
      std::fprintf(stderr, "daemon_lockstep_events: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  try {
    const std::string cfg = find_data(config).empty() ? config : find_data(config);
    Settings s = load_settings(cfg);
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
    Pipeline p(s, ls, targets, world.stamp_at(0));
    std::fprintf(stderr, "daemon_lockstep_events: %s on %s\n", path.c_str(), cfg.c_str());
    const std::uint64_t n = ls.run(p);
    p.print();
    std::fprintf(stderr, "daemon_lockstep_events: %llu samples, %llu events, %.1f s simulated\n",
                 static_cast<unsigned long long>(n), static_cast<unsigned long long>(p.events), ls.now_s());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daemon_lockstep_events: %s\n", e.what());
    return 1;
  }
  return 0;
}
