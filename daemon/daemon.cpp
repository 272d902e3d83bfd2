// The wiring of attentiond: devices from the registry, edges from the config, stages
// from the thread table; started and stopped in order. Read it beside the data-flow
// diagram in docs/architecture.md (tests/daemon/wiring_doc_check.cmake checks that the
// diagram's edge table and `attentiond --print-wiring` agree). What each stage does is
// in daemon/stages/, the socket's operations in daemon/operations.cpp.
#include "daemon/daemon.hpp"

#include <opencv2/core/utility.hpp>
#include <unistd.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <list>
#include <map>

#include "daemon/live_settings.hpp"
#include "daemon/operations.hpp"
#include "daemon/output.hpp"
#include "daemon/paths.hpp"
#include "daemon/queue.hpp"
#include "daemon/sdnotify.hpp"
#include "daemon/server.hpp"
#include "daemon/settings.hpp"
#include "daemon/sinks/record.hpp"
#include "daemon/sinks/sink.hpp"
#include "daemon/stages/driver.hpp"
#include "daemon/stages/gaze.hpp"
#include "daemon/stages/gesture.hpp"
#include "daemon/stages/joints.hpp"
#include "daemon/stages/setup.hpp"
#include "daemon/stages/tracker.hpp"
#include "daemon/stages/vision.hpp"
#include "daemon/stages/watchdog.hpp"
#include "daemon/threads.hpp"
#include "drivers/registry.hpp"
#ifdef ATT_HAVE_SIM_WORLD
#include "drivers/sim/world.hpp"
#endif

namespace att::daemon {

using Tracks = core::people::Tracks;

struct Daemon::Impl {
  Options opt;
  Settings settings;
  std::string config_file;
  drivers::Registry registry;
  drivers::DriverContext ctx;
  hal::Time started_at = hal::Clock::now();
  hal::Time origin_t = hal::Clock::now();
  std::vector<WiringEdge> wiring;  // every edge built below, for --print-wiring

  // ---- devices (one driver slot per role that has one)
  std::unique_ptr<hal::LaserScanner> laser_low, laser_high;
  std::unique_ptr<hal::TofCamera> tof;
  std::unique_ptr<hal::ColourCamera> colour;
  std::unique_ptr<hal::OdometrySource> odometry;
  std::unique_ptr<hal::JointBus> joints;
  std::list<DriverSlot> slots;  // stable addresses
  std::map<std::string, DriverSlot*> slot_by_role;

  // ---- edges (docs/architecture.md, "Thread edges")
  Doorbell tracker_bell, gesture_bell, vision_bell, watchdog_bell;
  std::unique_ptr<SampleQueue<hal::LaserScan>> q_low, q_high;
  std::unique_ptr<SampleQueue<hal::Odometry>> q_odom;
  std::unique_ptr<SampleQueue<hal::TofFrame>> q_tof;
  std::unique_ptr<SampleQueue<hal::ColourImage>> q_colour_gesture, q_colour_vision;
  hal::JointHistory joint_history;
  LatestBox<hal::JointStates> joints_for_gaze;
  LatestBox<hal::JointCommand> gaze_command;
  LatestBox<hal::Odometry> odom_for_gaze, odom_for_gesture;
  std::unique_ptr<LatestBox<Tracks>> tracks_for_gaze, tracks_for_vision, tracks_for_gesture;
  EventRing<LookAt> look_at_ring{16};
  EventRing<VerifiedTrack> verification_ring{64};
  LatestBox<std::uint32_t> viewed_for_tracker{0};
  LatestBox<GestureFocus> focus_for_gaze;
  Mailbox<std::vector<Target>> targets_for_gesture;
  std::unique_ptr<OutputStream> output;  // stages -> sinks
  SinkPort* socket_sink = nullptr;
  std::vector<std::unique_ptr<Sink>> sinks;  // the other consumers (daemon/sinks/)
  std::vector<SinkPort*> sink_ports;         // theirs, same order
  RequestChannel requests;                   // sinks -> the socket's operations
  ParamBoxes params;  // live parameters -> stages
  std::unique_ptr<LiveSettings> live;

  // ---- stages (daemon/stages/), run by the threads of the table
  std::unique_ptr<TrackerStage> tracker;
  std::unique_ptr<GazeStage> gaze;
  std::unique_ptr<GestureStage> gesture;
  std::unique_ptr<VisionStage> vision;
  std::unique_ptr<JointsStage> joints_stage;
  std::unique_ptr<WatchdogStage> watchdog;
  std::unique_ptr<Operations> operations;
  std::unique_ptr<CommandServer> server;
  StatusView status;

  // ---- threads
  std::list<TableThread> threads;
  std::atomic<bool> stop_flag{false};
  std::atomic<bool> finished{false};
  std::atomic<int> exit_code{0};
  Notifier notifier;
  bool started = false;

  explicit Impl(const Options& o) : opt(o) {
    config_file = opt.config_path.empty() ? default_config(opt.fake) : opt.config_path;
    settings = load_settings(config_file, opt.schema);
    if (!opt.socket_path.empty()) settings.daemon.socket_path = opt.socket_path;
    if (!opt.replay_path.empty()) use_replay(settings, opt.replay_path);
    if (!opt.log_level.empty()) settings.daemon.log_level = opt.log_level;
    if (!opt.debug_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(opt.debug_dir, ec);
      if (ec || !std::filesystem::is_directory(opt.debug_dir) || ::access(opt.debug_dir.c_str(), W_OK) != 0)
        throw std::runtime_error("--debug-dir " + opt.debug_dir + ": not a writable directory" +
                                 (ec ? " (" + ec.message() + ")" : std::string()));
    }
    if (opt.print_events >= 0) settings.daemon.print_events = opt.print_events != 0;
    else if (opt.fake) settings.daemon.print_events = true;
    live = std::make_unique<LiveSettings>(settings, params, opt, config_file);
    build_output();
    build_devices();
    build_edges();
    build_stages();
    record_output_edges();
#ifdef ATT_HAVE_SIM_WORLD
    if (ctx.world) {
      for (const std::string& name : ctx.world->label_textured_objects()) {
        spdlog::warn("sim: no texture image for object '{}' (<scenario dir>/../objects/{}.png or config/objects/ in "
                     "the data dirs); it is drawn as a plain name label, which the object database will not "
                     "recognise", name, name);
      }
    }
#endif
  }

  ~Impl() { stop(); }

  void edge(std::string from, std::string to, std::string primitive, std::string policy) {
    wiring.push_back({std::move(from), std::move(to), std::move(primitive), std::move(policy)});
  }

  // ------------------------------------------------------------ building ----

  void build_output() {
    const auto& q = settings.daemon.queues;
    SinkDepths d;
    d.events = static_cast<std::size_t>(q.event_depth);
    d.max_laser_beams = static_cast<std::size_t>(q.max_laser_beams);
    d.max_image_pixels = static_cast<std::size_t>(q.max_image_pixels);
    output = std::make_unique<OutputStream>(d);
    // sinks first (each event source then gets a ring per sink); the command socket is
    // the first, on the server thread
    socket_sink = &output->add_sink("server", Operations::consumes());
    sinks = make_sinks(settings, opt);
    for (auto& k : sinks) sink_ports.push_back(&output->add_sink(k->name(), k->consumes(), k->sample_depth()));
  }

  void record_output_edges() {
    std::vector<std::string> roles;
    for (const auto& d : slots) roles.push_back(d.role);
    for (auto& e : output_wiring(*output, roles)) wiring.push_back(std::move(e));
  }

  void build_devices() {
    drivers::register_builtin_drivers(registry);
    ctx.geometry = settings.geometry;
    ctx.sim_sensors = settings.sim_sensors;
    ctx.config_file = settings.file;
    ctx.dds = [this] { return dds_domain_and_config(settings.ros2, opt.fake); };  // the ros2 drivers
    const std::string scen_rel = opt.scenario.empty() ? settings.scenario : opt.scenario;
    ctx.scenario_path = find_data(scen_rel);
    if (ctx.scenario_path.empty()) ctx.scenario_path = scen_rel;  // the sim reports it missing
    // a scenario outside the data dirs still gets the shipped object textures
    for (const std::string& d : data_dirs()) {
      ctx.object_texture_dirs.push_back(d + "/config/objects");
      ctx.object_texture_dirs.push_back(d + "/objects");
    }
    ctx.head_joints = [this](hal::Time t) {
      auto q = joint_history.at(t);
      return q ? *q : std::array<double, hal::kJointCount>{};
    };
    YAML::Node devs = settings.devices ? settings.devices : YAML::Node(YAML::NodeType::Map);
    config::Reader dr(devs, settings.file, "devices", opt.schema);
    const std::string def = opt.fake ? "sim" : "none";
    auto make = [&]<class Dev>(const char* role, std::unique_ptr<Dev>& out) {
      config::Reader r = dr.child(role, std::string("device ") + role);
      std::string name = r.has("driver") ? r.node()["driver"].Scalar() : def;
      if (opt.fake && name != "none" && name != "fake" && name != "sim") {
        // --fake: every device on simulated hardware, whatever the config selects.
        config::Reader empty(YAML::Node(), settings.file, std::string("devices.") + role, opt.schema);
        out = registry.make<Dev>(ctx, role, empty, "sim");
      } else if (name == "none") {
        r.get_string("driver", def, std::string("driver for ") + role);
        r.finish();
        out = nullptr;
      } else {
        out = registry.make<Dev>(ctx, role, r, def);
      }
      if (out) {
        auto& s = slots.emplace_back();
        s.role = role;
        s.driver = out->driver_name();
        s.dev = out.get();
        s.events = &output->event_source(role);
        slot_by_role[role] = &s;
      }
    };
    make("laser_low", laser_low);
    make("laser_high", laser_high);
    make("tof", tof);
    make("colour", colour);
    make("odometry", odometry);
    make("joints", joints);
    dr.finish();
  }

  void build_edges() {
    const auto& q = settings.daemon.queues;
    const auto beams = static_cast<std::size_t>(q.max_laser_beams);
    const auto px = static_cast<std::size_t>(q.max_image_pixels);
    auto scan_init = [beams](hal::LaserScan& s) {
      s.ranges_m.reserve(beams);
      s.intensities.reserve(beams);
    };
    auto tof_init = [px](hal::TofFrame& f) {
      f.depth_m.reserve(px);
      f.amplitude.reserve(px);
    };
    auto colour_init = [px](hal::ColourImage& c) { c.bgr.reserve(px * 3); };
    auto queue = [&]<class T>(std::unique_ptr<SampleQueue<T>>& out, const char* from, const char* to, int depth,
                              OverflowPolicy policy, std::function<void(T&)> init, Doorbell* bell) {
      out = std::make_unique<SampleQueue<T>>(std::string(from) + "->" + to, static_cast<std::size_t>(depth), policy,
                                             init, bell);
      edge(from, to, "SampleQueue", to_string(policy));
    };
    using P = OverflowPolicy;
    if (laser_low) queue(q_low, "laser_low", "tracker", q.laser_depth, P::kDropNewest, {scan_init}, &tracker_bell);
    if (laser_high) queue(q_high, "laser_high", "tracker", q.laser_depth, P::kDropNewest, {scan_init}, &tracker_bell);
    if (odometry) queue(q_odom, "odometry", "tracker", q.odom_depth, P::kDropNewest, {}, &tracker_bell);
    if (tof) queue(q_tof, "tof", "gesture", q.tof_depth, P::kSkipToLatest, {tof_init}, &gesture_bell);
    if (colour) {
      queue(q_colour_gesture, "colour", "gesture", q.colour_depth, P::kSkipToLatest, {colour_init}, nullptr);
      queue(q_colour_vision, "colour", "vision", q.colour_depth, P::kSkipToLatest, {colour_init}, &vision_bell);
    }
    Tracks empty;
    empty.reserve(kMaxTracks);
    for (auto* box : {&tracks_for_gaze, &tracks_for_vision, &tracks_for_gesture})
      *box = std::make_unique<LatestBox<Tracks>>(empty);
  }

  void build_stages() {
    // Each edge is recorded once, at the stage that reads it (the SampleQueues in
    // build_edges, the output stream's sinks in build_output).
    edge("vision", "tracker", "EventRing<VerifiedTrack>", "drop-newest");
    edge("gaze", "tracker", "LatestBox<viewed id>", "latest wins");
    tracker = std::make_unique<TrackerStage>(
        TrackerStage::Edges{tracker_bell, q_low.get(), q_high.get(), q_odom.get(), verification_ring,
                            viewed_for_tracker, {tracks_for_gaze.get(), tracks_for_vision.get(),
                                                 tracks_for_gesture.get()},
                            &output->tracks(), output->event_source("tracker")},
        tracker_algorithms(settings));

    edge("tracker", "gaze", "LatestBox<Tracks>", "latest wins");
    if (odometry) edge("odometry", "gaze", "LatestBox<Odometry>", "latest wins");
    if (joints) edge("joints", "gaze", "LatestBox<JointStates>", "latest wins");
    edge("gesture", "gaze", "LatestBox<GestureFocus>", "latest wins");
    edge("server", "gaze", "EventRing<LookAt>", "refused with busy");
    edge("settings", "gaze", "LatestBox<GazeParams>", "latest wins");
    gaze = std::make_unique<GazeStage>(
        GazeStage::Edges{*tracks_for_gaze, odom_for_gaze, joints_for_gaze, focus_for_gaze, look_at_ring, gaze_command,
                         viewed_for_tracker},
        params.gaze, core::gaze::GazeScheduler(settings.gaze, settings.geometry),
        std::chrono::milliseconds(settings.daemon.gaze_period_ms));

    auto pointing = make_pointing(settings);
    auto showing = make_showing(settings);
    live->set_showing_enabled(showing != nullptr);
    // OpenCV's own worker pool would run the cascades and feature extraction of the vision
    // and gesture threads on every core, beside the real-time threads and outside the
    // thread table: the daemon's algorithms run on the thread that calls them.
    cv::setNumThreads(1);
    std::vector<Target> targets = settings.targets;
#ifdef ATT_HAVE_SIM_WORLD
    if (ctx.world && targets.empty() && settings.targets_from_scenario) {
      for (const auto& t : ctx.world->scenario().targets) targets.push_back({t.name, t.position_m});
      settings.targets = targets;
    }
#endif
    GestureStage::Config gc{settings.geometry, settings.pointing.target.use_eye_hand,
                            settings.gaze.default_head_height_m,
                            static_cast<std::size_t>(settings.daemon.queues.max_image_pixels), targets, opt.debug_dir};
    edge("tracker", "gesture", "LatestBox<Tracks>", "latest wins");
    if (odometry) edge("odometry", "gesture", "LatestBox<Odometry>", "latest wins");
    if (joints) edge("joints", "gesture", "JointHistory", "mutex, last 512");
    edge("server", "gesture", "Mailbox<targets>", "latest wins");
    edge("settings", "gesture", "LatestBox<GestureParams>", "latest wins");
    edge("settings", "gesture", "Mailbox<ShowingPipeline>", "latest wins");
    gesture = std::make_unique<GestureStage>(
        GestureStage::Edges{gesture_bell, q_tof.get(), q_colour_gesture.get(), *tracks_for_gesture, odom_for_gesture,
                            joint_history, targets_for_gesture, params.showing, output->event_source("gesture"),
                            focus_for_gaze},
        params.gesture, std::move(gc), std::move(pointing), std::move(showing));

    edge("tracker", "vision", "LatestBox<Tracks>", "latest wins");
    if (joints) edge("joints", "vision", "JointHistory", "mutex, last 512");
    if (joints && ctx.world) edge("joints", "sim cameras", "JointHistory", "mutex, last 512");
    edge("settings", "vision", "LatestBox<VisionParams>", "latest wins");
    vision = std::make_unique<VisionStage>(
        VisionStage::Edges{vision_bell, q_colour_vision.get(), *tracks_for_vision, joint_history, verification_ring},
        params.vision, make_verifier(settings), settings.geometry);

    if (joints) {
      edge("gaze", "joints", "LatestBox<JointCommand>", "latest wins");
      joints_stage = std::make_unique<JointsStage>(
          JointsStage::Edges{*joints, *slot_by_role["joints"], gaze_command, joint_history, {&joints_for_gaze},
                             &output->joints()},
          params.drivers, std::chrono::milliseconds(settings.daemon.actuator_period_ms));
    }

    status.mode = opt.fake ? "fake" : "config";
    status.config = config_file;
    status.scenario = opt.fake ? nlohmann::json(ctx.scenario_path) : nlohmann::json(nullptr);
    status.started_at = started_at;
    status.drivers = &slots;
    status.threads = &threads;
    status.output = output.get();
    for (auto& k : sinks) status.sink_state[k->name()] = [p = k.get()] { return p->status(); };
    for (auto& k : sinks) for (auto& op : k->ops()) status.sink_ops[op.name] = op.handle;
    auto addq = [&](auto& q) {
      if (q) status.queues.push_back({q->name(), to_string(q->policy()), q->depth(), [p = q.get()] { return p->counters(); }});
    };
    addq(q_low), addq(q_high), addq(q_odom), addq(q_tof), addq(q_colour_gesture), addq(q_colour_vision);
    for (const char* src : {"tracker", "gesture"}) {
      status.queues.push_back({std::string(src) + "->server (events)", "drop-newest",
                               static_cast<std::size_t>(settings.daemon.queues.event_depth),
                               [this, src] { return socket_sink->event_counters(src); }});
    }
    status.stages = {{"verifier_runs", &vision->stats().verifier_runs},
                     {"showing_rebuilds", &gesture->stats().showing_swaps},
                     {"gesture_frames", &gesture->stats().frames},
                     {"gesture_focus_frames", &gesture->stats().focus_frames},
                     {"gaze_gesture_steps", &gaze->stats().gesture_steps}};
  }

  // ------------------------------------------------------------- threads ----

  void spawn(const char* name, std::function<void(LoopStats&)> body) {
    const ThreadSpec& spec = thread_spec(name);
    auto it = settings.daemon.threads.find(name);
    const config::ThreadOverride* ov = it == settings.daemon.threads.end() ? nullptr : &it->second;
    threads.emplace_back(spec, settings.daemon.realtime, ov, std::move(body), [name](const std::string& why) {
      spdlog::warn("realtime: thread {}: {}; running with normal scheduling", name, why);
    });
  }

  /// A sensor's thread: the generic driver loop reading into the queue `q`, then
  /// `also(sample)` (the other consumers), then publishing to q's consumer.
  template <class Dev, class Sample, class Also>
  void spawn_sensor(const char* role, Dev& dev, SampleQueue<Sample>& q, Also also) {
    spawn(role, [this, role, &dev, &q, also](LoopStats& ls) {
      driver_loop<Sample>(
          *slot_by_role[role], params.drivers, stop_flag, ls, [&dev](Sample& s, hal::Duration t) { return dev.read(s, t); },
          [&q]() -> Sample& { return q.acquire(); },
          [&q, &also](Sample& s) {
            also(s);
            q.publish();
          });
    });
  }

  void start_driver_threads() {
    if (laser_low)
      spawn_sensor("laser_low", *laser_low, *q_low, [this](const hal::LaserScan& s) {
        output->scans(Topic::kScanLow).publish(s);
      });
    if (laser_high)
      spawn_sensor("laser_high", *laser_high, *q_high, [this](const hal::LaserScan& s) {
        output->scans(Topic::kScanHigh).publish(s);
      });
    if (odometry)
      spawn_sensor("odometry", *odometry, *q_odom, [this](const hal::Odometry& o) {
        odom_for_gaze.write(o);
        odom_for_gesture.write(o);
        output->odometry().publish(o);
      });
    if (tof) spawn_sensor("tof", *tof, *q_tof, [this](const hal::TofFrame& f) { output->tof().publish(f); });
    if (colour)
      spawn_sensor("colour", *colour, *q_colour_vision, [this](const hal::ColourImage& img) {
        // second consumer: copy into its own preallocated slot (no allocation)
        q_colour_gesture->acquire() = img;
        q_colour_gesture->publish();
        output->colour().publish(img);
      });
    if (joints_stage) spawn("joints", [this](LoopStats& ls) { joints_stage->run(stop_flag, ls); });
  }

  // ------------------------------------------------------------ lifecycle ----

  void start() {
    if (started) return;
    started = true;
    if (ctx.world) {
      // the scenario starts now, not when the config was read
      ctx.world_t0 = hal::Clock::now();
      ctx.world->set_t0(ctx.world_t0);
    }
    const std::string memory_lock_error = lock_memory(settings.daemon.realtime);
    status.memory_locked = memory_lock_error.empty() && settings.daemon.realtime == config::RealtimeMode::kEnforce;
    status.realtime = settings.daemon.realtime;
    if (!memory_lock_error.empty()) spdlog::warn("realtime: {}; continuing without", memory_lock_error);
    for (auto& d : slots) {
      try {
        d.dev->configure();
        d.dev->start();
      } catch (const std::exception& e) {
        // only the failed device goes down
        d.state = static_cast<int>(hal::HealthState::kFailed);
        spdlog::error("{} ({}): cannot start: {}", d.role, d.driver, e.what());
        emit_fault(d, EventKind::kDriverFault, std::string("cannot start: ") + e.what(), hal::Clock::now());
      }
    }
    if (ctx.world_t0 != hal::Time{}) origin_t = ctx.world_t0;
    operations = std::make_unique<Operations>(Operations::Edges{*socket_sink, look_at_ring, targets_for_gesture}, *live,
                                              params.socket, settings.targets, status, origin_t);
    server = std::make_unique<CommandServer>(*operations, settings.daemon.socket_path, settings.daemon.socket_mode,
                                             listen_fds(), settings.daemon, socket_sink->bell());
    server->set_event_publisher([out = &output->event_source("server")](const Event& e) { out->publish(e); });
    requests.set_bell(&socket_sink->bell());
    server->set_requests(&requests);
    for (std::size_t i = 0; i < sinks.size(); ++i)
      sinks[i]->attach(*sink_ports[i], SinkContext{origin_t, &requests, server->run_id(), &output->event_source(sinks[i]->name())});
    status.server = server.get();
    server->set_console([this](const Event& e) {
      if (!params.socket.print_events.load()) return;
      std::printf("%s\n", to_line(e, origin_t).c_str());
      std::fflush(stdout);
    });
    const hal::Time scenario_end =
        ctx.scenario_duration_s > 0 ? ctx.world_t0 + hal::from_seconds(ctx.scenario_duration_s) : hal::Time{};
    const WatchdogStage::Config wc{std::chrono::milliseconds(settings.daemon.watchdog_period_ms),
                                   std::chrono::milliseconds(settings.daemon.stall_timeout_ms), started_at,
                                   opt.duration_s, scenario_end,
                                   std::filesystem::path(ctx.scenario_path).stem().string(), opt.exit_at_scenario_end};
    watchdog = std::make_unique<WatchdogStage>(
        WatchdogStage::Edges{watchdog_bell, slots, threads, notifier, [this] { return operations->status_line(); },
                             output->event_source("watchdog"), finished},
        wc);
    // consumers first, so the first samples find someone waiting
    spawn("server", [this](LoopStats& ls) { server->run(stop_flag, ls); });
    spawn("tracker", [this](LoopStats& ls) { tracker->run(stop_flag, ls); });
    spawn("gaze", [this](LoopStats& ls) { gaze->run(stop_flag, ls); });
    spawn("gesture", [this](LoopStats& ls) { gesture->run(stop_flag, ls); });
    spawn("vision", [this](LoopStats& ls) { vision->run(stop_flag, ls); });
    for (auto& k : sinks) spawn(k->name(), [this, p = k.get()](LoopStats& ls) { p->run(stop_flag, ls); });
    start_driver_threads();
    spawn("watchdog", [this](LoopStats& ls) { watchdog->run(stop_flag, ls); });
    spdlog::info("attentiond {} running: config {}, socket {}{}, {} devices, realtime {}", ATT_VERSION, config_file,
                 server->path(), server->socket_activated() ? " (socket activation)" : "", slots.size(),
                 status.memory_locked ? "on" : "off");
    notifier.ready();
    notifier.status(operations->status_line());
  }

  void stop() {
    if (!started) return;
    started = false;
    notifier.stopping();
    spdlog::info("stopping");
    stop_flag = true;
    for (auto* b : {&tracker_bell, &gesture_bell, &vision_bell, &socket_sink->bell(), &watchdog_bell}) b->ring();
    for (auto* p : sink_ports) p->bell().ring();
    for (auto& t : threads) t.join();
    for (auto& k : sinks) k->close();
    for (auto& d : slots) {
      try {
        d.dev->stop();
      } catch (const std::exception& e) {
        spdlog::warn("{}: stop: {}", d.role, e.what());
      }
    }
    if (server) server->close_all();
    threads.clear();
    spdlog::info("stopped");
  }
};

Daemon::Daemon(const Options& o) : impl_(std::make_unique<Impl>(o)) {}
Daemon::~Daemon() = default;
void Daemon::start() { impl_->start(); }
void Daemon::stop() { impl_->stop(); }
void Daemon::reload() { impl_->live->reload(); }
bool Daemon::finished() const { return impl_->finished.load(); }
int Daemon::exit_code() const { return impl_->exit_code.load(); }
std::string Daemon::socket_path() const { return impl_->server ? impl_->server->path() : impl_->settings.daemon.socket_path; }
const std::vector<WiringEdge>& Daemon::wiring() const { return impl_->wiring; }

}  // namespace att::daemon
