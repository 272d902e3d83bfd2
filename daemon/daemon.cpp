#include "daemon/daemon.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "core/people/track.hpp"
#include "core/pointing/pointing_pipeline.hpp"
#include "core/showing/showing_pipeline.hpp"
#include "core/verify/verifier.hpp"
#include "daemon/events.hpp"
#include "daemon/log.hpp"
#include "daemon/paths.hpp"
#include "daemon/queue.hpp"
#include "daemon/sdnotify.hpp"
#include "daemon/server.hpp"
#include "daemon/settings.hpp"
#include "daemon/threads.hpp"
#include "drivers/registry.hpp"
#include "hal/device.hpp"
#include "hal/geometry.hpp"
#ifdef ATT_HAVE_SIM_WORLD
#include "drivers/sim/world.hpp"
#endif

namespace att::daemon {

namespace {

using nlohmann::json;
using people_tracks = core::people::Tracks;
constexpr auto kReadTimeout = std::chrono::milliseconds(100);
constexpr auto kErrorBackoff = std::chrono::milliseconds(100);
constexpr auto kMergeWait = std::chrono::milliseconds(30);   // wait for the other laser this long
constexpr auto kPairWindow = std::chrono::milliseconds(15);  // scans closer than this are one update
constexpr std::size_t kMaxTracks = 64;
constexpr double kDefaultLookHeight_m = 1.6;
// ToF frames are processed only while a track is this close (the robot approaches its
// partner before gestures, paper Sec. I; the ToF range is 5 m) and is a person or likely
// one: verified, or a candidate that has lived kGestureMinAge and is still detected in a
// quarter of the scans. The idle daemon must not run face detection on empty rooms, nor
// on the short-lived candidates a chair back or a door frame sometimes starts (they die
// within tracking.max_coast_candidate_s = 1 s).
constexpr double kGestureRange_m = 4.0;
constexpr hal::Duration kGestureMinAge = std::chrono::seconds(1);
constexpr double kGestureMinDetectionRate = 0.25;
// The verifier searches only tracks a laser detected this recently (vision_loop).
constexpr hal::Duration kVerifyDetectedWithin = std::chrono::milliseconds(250);

bool worth_gestures(const core::people::Track& t) {
  if (t.position_base_m.norm() >= kGestureRange_m) return false;
  if (t.state == core::people::TrackState::kVerified) return true;
  return t.stamp - t.first_seen >= kGestureMinAge && t.detection_rate >= kGestureMinDetectionRate;
}

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }
std::int64_t ns(hal::Time t) { return t.time_since_epoch().count(); }

/// Everything the daemon knows about one device role, written by its driver thread.
struct DriverSlot {
  std::string role;
  std::string driver;
  hal::Device* dev = nullptr;
  std::atomic<std::uint64_t> samples{0}, errors{0}, timeouts{0};
  std::atomic<std::int64_t> last_stamp_ns{0}, last_rx_ns{0};
  std::atomic<double> rate_hz{0};
  std::atomic<int> state{static_cast<int>(hal::HealthState::kOk)};
  std::atomic<bool> ended{false};
  // watchdog-only
  std::uint64_t prev_samples = 0;
  hal::Time prev_t{};
  explicit DriverSlot(std::size_t event_depth, Doorbell* bell) : events(event_depth, bell) {}
  EventRing<Event> events;
};

struct LookAt {
  enum class Kind : std::uint8_t { kPerson, kPoint, kCancel } kind = Kind::kCancel;
  std::uint32_t person = 0;
  double point[3] = {0, 0, 0};  ///< odom frame
  double duration_s = 0;
};

struct VerifiedTrack {
  std::uint32_t id = 0;
  hal::Time stamp{};
  double face_height_m = 0;
};

struct LiveParams {
  std::atomic<double> look_at_duration_s{5.0};
  std::atomic<int> stale_after_ms{500};
  std::atomic<int> fault_log_interval_ms{5000};
  std::atomic<bool> print_events{false};
  std::atomic<double> pointing_max_target_m{1.0};  ///< gesture thread: target matching
  std::atomic<double> verify_rate_hz{0.0};         ///< vision thread: verifier runs per second
};

/// What the gesture thread is attending to, for the gaze (issue 6: keep the face and
/// the hand / shown object in the ToF camera's view while a gesture is going on).
struct GestureFocus {
  bool active = false;
  std::uint32_t person = 0;
  Eigen::Vector3d head_odom_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_odom_m = Eigen::Vector3d::Zero();  ///< pointing hand or shown object
  hal::Time until{};
};
// Focus is kept this long after the last frame that saw the gesture (brief losses of the
// arm or the object must not swing the head away).
constexpr auto kGestureFocusHold = std::chrono::milliseconds(1000);

}  // namespace

struct Daemon::Impl : public ServerBackend {
  Options opt;
  Settings settings;
  std::string config_file;
  drivers::Registry registry;
  drivers::DriverContext ctx;
  hal::Time started_at = hal::Clock::now();
  hal::Time origin_t = hal::Clock::now();

  // devices
  std::unique_ptr<hal::LaserScanner> laser_low, laser_high;
  std::unique_ptr<hal::TofCamera> tof;
  std::unique_ptr<hal::ColourCamera> colour;
  std::unique_ptr<hal::OdometrySource> odometry;
  std::unique_ptr<hal::JointBus> joints;
  std::list<DriverSlot> slots;  // stable addresses
  std::map<std::string, DriverSlot*> slot_by_role;

  // edges
  Doorbell tracker_bell, gesture_bell, vision_bell, server_bell, watchdog_bell;
  std::unique_ptr<SampleQueue<hal::LaserScan>> q_low, q_high;
  std::unique_ptr<SampleQueue<hal::Odometry>> q_odom;
  std::unique_ptr<SampleQueue<hal::TofFrame>> q_tof;
  std::unique_ptr<SampleQueue<hal::ColourImage>> q_colour_gesture, q_colour_vision;
  hal::JointHistory joint_history;
  LatestBox<hal::JointStates> joints_for_server;
  LatestBox<hal::JointStates> joints_for_gaze;
  LatestBox<hal::JointCommand> gaze_command;
  LatestBox<hal::Odometry> odom_for_gaze, odom_for_server;
  std::unique_ptr<LatestBox<people_tracks>> tracks_for_gaze, tracks_for_server, tracks_for_vision, tracks_for_gesture;
  LatestBox<hal::Odometry> odom_for_gesture, odom_for_vision;
  std::unique_ptr<EventRing<Event>> tracker_events, gesture_events, vision_events, watchdog_events;
  std::unique_ptr<EventRing<LookAt>> look_at_ring;
  std::unique_ptr<EventRing<VerifiedTrack>> verification_ring;
  Mailbox<std::vector<Target>> targets_for_gesture;

  // algorithms (owned by their threads once running)
  std::optional<core::people::LegDetector> leg_detector;
  core::people::TorsoDetector torso_detector;
  core::tracking::PersonTracker tracker;
  std::optional<core::gaze::GazeScheduler> gaze;
  std::unique_ptr<core::pointing::PointingPipeline> pointing;
  std::unique_ptr<core::showing::ShowingPipeline> showing;  // the gesture thread's once running
  bool showing_enabled = false;  // set before the threads start (read by set / SIGHUP)
  std::unique_ptr<core::verify::Verifier> verifier;
  LatestBox<std::uint32_t> viewed_for_tracker{0};
  // live parameters for the algorithm threads (writers serialised by settings_mutex)
  LatestBox<core::gaze::GazeParams> gaze_params_box;
  LatestBox<GestureFocus> focus_for_gaze;
  Mailbox<std::unique_ptr<core::showing::ShowingPipeline>> showing_for_gesture;

  // server-side state
  std::vector<Target> targets;  // server thread's copy
  people_tracks server_tracks;
  hal::JointStates server_joints{};
  hal::Odometry server_odom{};

  // threads
  std::list<TableThread> threads;
  std::atomic<bool> stop_flag{false};
  std::atomic<bool> finished{false};
  std::atomic<int> exit_code{0};
  std::atomic<bool> scenario_end_sent{false};
  std::unique_ptr<CommandServer> server;
  Notifier notifier;
  LiveParams live;
  struct StageStats {
    std::atomic<std::uint64_t> verifier_runs{0}, showing_swaps{0}, focus_frames{0}, gaze_gesture_steps{0};
  } stage_stats;
  std::mutex settings_mutex;  // settings.doc for get/set/reload (server + main thread)
  std::set<std::string> pending_restart;  // changed in the file by SIGHUP, not applied
  bool memory_locked = false;
  std::string memory_lock_error;
  bool started = false;

  explicit Impl(const Options& o) : opt(o), torso_detector(), tracker() {
    config_file = opt.config_path.empty() ? default_config(opt.fake) : opt.config_path;
    settings = load_settings(config_file, opt.schema);
    if (!opt.socket_path.empty()) settings.daemon.socket_path = opt.socket_path;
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
    apply_live(settings);
    build_devices();
    build_edges();
    leg_detector_setup();
    tracker = core::tracking::PersonTracker(settings.tracker);
    torso_detector = core::people::TorsoDetector(settings.people.torso);
    gaze.emplace(settings.gaze, settings.geometry);
    stages_setup();
    targets = settings.targets;
#ifdef ATT_HAVE_SIM_WORLD
    if (ctx.world && targets.empty() && settings.targets_from_scenario) {
      for (const auto& t : ctx.world->scenario().targets) targets.push_back({t.name, t.position_m});
      settings.targets = targets;
    }
    if (ctx.world) {
      for (const std::string& name : ctx.world->label_textured_objects()) {
        spdlog::warn("sim: no texture image for object '{}' (<scenario dir>/../objects/{}.png or config/objects/ in "
                     "the data dirs); it is drawn as a plain name label, which the object database will not "
                     "recognise", name, name);
      }
    }
#endif
  }

  ~Impl() override { stop(); }

  // ------------------------------------------------------------ building ----

  void build_devices() {
    drivers::register_builtin_drivers(registry);
    ctx.geometry = settings.geometry;
    ctx.sim_sensors = settings.sim_sensors;
    ctx.config_file = settings.file;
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
    auto role_reader = [&](const char* role) { return dr.child(role, std::string("device ") + role); };
    const std::string def = opt.fake ? "sim" : "none";
    auto make = [&]<class Dev>(const char* role, std::unique_ptr<Dev>& out) {
      config::Reader r = role_reader(role);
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
        auto& s = slots.emplace_back(static_cast<std::size_t>(settings.daemon.queues.event_depth), &server_bell);
        s.role = role;
        s.driver = out->driver_name();
        s.dev = out.get();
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
    if (laser_low)
      q_low = std::make_unique<SampleQueue<hal::LaserScan>>("laser_low->tracker", q.laser_depth,
                                                            OverflowPolicy::kDropNewest, scan_init, &tracker_bell);
    if (laser_high)
      q_high = std::make_unique<SampleQueue<hal::LaserScan>>("laser_high->tracker", q.laser_depth,
                                                             OverflowPolicy::kDropNewest, scan_init, &tracker_bell);
    if (odometry)
      q_odom = std::make_unique<SampleQueue<hal::Odometry>>("odometry->tracker", q.odom_depth,
                                                            OverflowPolicy::kDropNewest, nullptr, &tracker_bell);
    if (tof)
      q_tof = std::make_unique<SampleQueue<hal::TofFrame>>("tof->gesture", q.tof_depth, OverflowPolicy::kSkipToLatest,
                                                           tof_init, &gesture_bell);
    if (colour) {
      q_colour_gesture = std::make_unique<SampleQueue<hal::ColourImage>>(
          "colour->gesture", q.colour_depth, OverflowPolicy::kSkipToLatest, colour_init, nullptr);
      q_colour_vision = std::make_unique<SampleQueue<hal::ColourImage>>(
          "colour->vision", q.colour_depth, OverflowPolicy::kSkipToLatest, colour_init, &vision_bell);
    }
    people_tracks empty;
    empty.reserve(kMaxTracks);
    tracks_for_gaze = std::make_unique<LatestBox<people_tracks>>(empty);
    tracks_for_server = std::make_unique<LatestBox<people_tracks>>(empty);
    tracks_for_vision = std::make_unique<LatestBox<people_tracks>>(empty);
    tracks_for_gesture = std::make_unique<LatestBox<people_tracks>>(empty);
    const auto ed = static_cast<std::size_t>(q.event_depth);
    tracker_events = std::make_unique<EventRing<Event>>(ed, &server_bell);
    gesture_events = std::make_unique<EventRing<Event>>(ed, &server_bell);
    vision_events = std::make_unique<EventRing<Event>>(ed, &server_bell);
    watchdog_events = std::make_unique<EventRing<Event>>(ed, &server_bell);
    look_at_ring = std::make_unique<EventRing<LookAt>>(16);
    verification_ring = std::make_unique<EventRing<VerifiedTrack>>(64);
    server_tracks.reserve(kMaxTracks);
  }

  void leg_detector_setup() {
    const std::string path = find_data(settings.people.leg_model);
    if (path.empty()) {
      spdlog::warn("legs: model '{}' not found in {}; leg detection off (torso laser only)", settings.people.leg_model,
                   fmt::join(data_dirs(), ":"));
      return;
    }
    try {
      leg_detector.emplace(settings.people.legs, path);
    } catch (const std::exception& e) {
      spdlog::warn("legs: {}; leg detection off", e.what());
    }
  }

  void stages_setup() {
    try {
      auto casc = core::pointing::default_cascades();
      pointing = std::make_unique<core::pointing::PointingPipeline>(settings.pointing, find_data(settings.pointing_model),
                                                                     casc);
    } catch (const std::exception& e) {
      spdlog::warn("pointing: {}; pointing gestures off", e.what());
    }
    const std::string db = find_data(settings.showing.database_path);
    if (db.empty()) {
      spdlog::warn("showing: object database '{}' not found; showing gestures off", settings.showing.database_path);
    } else {
      try {
        showing = std::make_unique<core::showing::ShowingPipeline>(settings.showing.params, db);
        showing_enabled = true;
      } catch (const std::exception& e) {
        spdlog::warn("showing: {}; showing gestures off", e.what());
      }
    }
    // OpenCV's own worker pool would run the cascades and feature extraction of the vision
    // and gesture threads on every core, beside the real-time threads and outside the
    // thread table: the daemon's algorithms run on the thread that calls them.
    cv::setNumThreads(1);
    try {
      verifier = std::make_unique<core::verify::Verifier>(settings.verify);
    } catch (const std::exception& e) {
      spdlog::warn("verify: {}; person verification off", e.what());
    }
  }

  void apply_live(const Settings& s) {
    live.look_at_duration_s = s.daemon.look_at_duration_s;
    live.stale_after_ms = s.daemon.stale_after_ms;
    live.fault_log_interval_ms = s.daemon.fault_log_interval_ms;
    live.print_events = s.daemon.print_events;
    live.pointing_max_target_m = s.pointing.target.max_distance_m;
    live.verify_rate_hz = s.verify_rate_hz;
    gaze_params_box.write(s.gaze);
    if (spdlog::get("attentiond")) spdlog::set_level(spdlog::level::from_str(s.daemon.log_level));
  }

  /// Applies the live parameters of `fresh` (validated) whose keys changed, and keeps
  /// them as the running settings. Caller holds settings_mutex. Returns false (and
  /// changes nothing) if the showing stage could not be rebuilt.
  void apply_changed(const Settings& fresh, const std::vector<std::string>& changed) {
    bool showing_changed = false;
    for (const auto& k : changed) showing_changed = showing_changed || (is_live_key(k) && k.rfind("showing.", 0) == 0);
    if (showing_changed && showing_enabled) {
      // built here (server / main thread: loads the object database), swapped in by the
      // gesture thread between frames; the stage's tracking state starts afresh
      const std::string db = find_data(settings.showing.database_path);
      auto next = std::make_unique<core::showing::ShowingPipeline>(fresh.showing.params, db);
      showing_for_gesture.post(std::move(next));
    }
    apply_live(fresh);
    settings.daemon.look_at_duration_s = fresh.daemon.look_at_duration_s;
    settings.daemon.log_level = fresh.daemon.log_level;
    settings.daemon.print_events = fresh.daemon.print_events;
    settings.daemon.stale_after_ms = fresh.daemon.stale_after_ms;
    settings.daemon.fault_log_interval_ms = fresh.daemon.fault_log_interval_ms;
    settings.gaze = fresh.gaze;
    settings.pointing.target.max_distance_m = fresh.pointing.target.max_distance_m;
    if (showing_changed) settings.showing.params = fresh.showing.params;
    settings.verify_rate_hz = fresh.verify_rate_hz;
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

  LoopStats* stats_of(std::string_view name) {
    for (auto& t : threads) {
      if (t.spec().name == name) return &t.stats();
    }
    return nullptr;
  }

  void emit_fault(DriverSlot& d, EventKind kind, const std::string& reason, hal::Time now) {
    Event e;
    e.kind = kind;
    e.stamp = now;
    e.name.set(d.role);
    e.detail.set(reason);
    d.events.push(e);
  }

  /// The loop of every sensor driver thread: read into a queue slot, publish, keep
  /// the counters and the health state machine (ok -> degraded (stale) / failed).
  template <class Sample, class ReadFn, class AcquireFn, class PublishFn>
  void driver_loop(DriverSlot& d, LoopStats& ls, ReadFn read, AcquireFn acquire, PublishFn publish) {
    RateLimit limit(std::chrono::milliseconds(live.fault_log_interval_ms.load()));
    hal::Time last_rx = hal::Clock::now();
    while (!stop_flag.load(std::memory_order_relaxed)) {
      ls.beat(hal::Clock::now());
      Sample& slot = acquire();
      const hal::ReadStatus st = read(slot);
      const hal::Time now = hal::Clock::now();
      auto state = static_cast<hal::HealthState>(d.state.load(std::memory_order_relaxed));
      switch (st) {
        case hal::ReadStatus::kOk: {
          d.samples.fetch_add(1, std::memory_order_relaxed);
          d.last_stamp_ns.store(ns(slot.header.stamp), std::memory_order_relaxed);
          d.last_rx_ns.store(ns(now), std::memory_order_relaxed);
          last_rx = now;
          publish(slot);
          if (state != hal::HealthState::kOk) {
            d.state.store(static_cast<int>(hal::HealthState::kOk));
            emit_fault(d, EventKind::kDriverRecovered, "", now);
            spdlog::info("{}: recovered", d.role);
          }
          break;
        }
        case hal::ReadStatus::kTimeout: {
          d.timeouts.fetch_add(1, std::memory_order_relaxed);
          const auto stale = std::chrono::milliseconds(live.stale_after_ms.load(std::memory_order_relaxed));
          if (state == hal::HealthState::kOk && now - last_rx > stale) {
            d.state.store(static_cast<int>(hal::HealthState::kDegraded));
            const std::string why = "no data for " + std::to_string(stale.count()) + " ms";
            emit_fault(d, EventKind::kDriverFault, why, now);
            spdlog::warn("{}: {}", d.role, why);
          }
          break;
        }
        case hal::ReadStatus::kError: {
          d.errors.fetch_add(1, std::memory_order_relaxed);
          const std::string why = d.dev->health().reason;
          if (state != hal::HealthState::kFailed) {
            d.state.store(static_cast<int>(hal::HealthState::kFailed));
            emit_fault(d, EventKind::kDriverFault, why.empty() ? "read error" : why, now);
          }
          limit.set_interval(std::chrono::milliseconds(live.fault_log_interval_ms.load()));
          std::uint64_t suppressed = 0;
          if (limit.allow(now, &suppressed)) {
            spdlog::error("{}: read failed: {}{}", d.role, why,
                          suppressed ? fmt::format(" ({} similar suppressed)", suppressed) : std::string());
          }
          std::this_thread::sleep_until(now + kErrorBackoff);
          break;
        }
        case hal::ReadStatus::kEnd: {
          d.ended = true;
          emit_fault(d, EventKind::kDriverFault, "end of data", now);
          spdlog::info("{}: end of data", d.role);
          return;
        }
      }
      ls.loop_done(hal::Clock::now() - now);
    }
  }

  void start_driver_threads() {
    if (laser_low) {
      spawn("laser_low", [this](LoopStats& ls) {
        driver_loop<hal::LaserScan>(
            *slot_by_role["laser_low"], ls, [this](hal::LaserScan& s) { return laser_low->read(s, kReadTimeout); },
            [this]() -> hal::LaserScan& { return q_low->acquire(); }, [this](hal::LaserScan&) { q_low->publish(); });
      });
    }
    if (laser_high) {
      spawn("laser_high", [this](LoopStats& ls) {
        driver_loop<hal::LaserScan>(
            *slot_by_role["laser_high"], ls, [this](hal::LaserScan& s) { return laser_high->read(s, kReadTimeout); },
            [this]() -> hal::LaserScan& { return q_high->acquire(); }, [this](hal::LaserScan&) { q_high->publish(); });
      });
    }
    if (odometry) {
      spawn("odometry", [this](LoopStats& ls) {
        driver_loop<hal::Odometry>(
            *slot_by_role["odometry"], ls, [this](hal::Odometry& s) { return odometry->read(s, kReadTimeout); },
            [this]() -> hal::Odometry& { return q_odom->acquire(); },
            [this](hal::Odometry& o) {
              odom_for_gaze.write(o);
              odom_for_server.write(o);
              odom_for_gesture.write(o);
              odom_for_vision.write(o);
              q_odom->publish();
            });
      });
    }
    if (tof) {
      spawn("tof", [this](LoopStats& ls) {
        driver_loop<hal::TofFrame>(
            *slot_by_role["tof"], ls, [this](hal::TofFrame& s) { return tof->read(s, kReadTimeout); },
            [this]() -> hal::TofFrame& { return q_tof->acquire(); }, [this](hal::TofFrame&) { q_tof->publish(); });
      });
    }
    if (colour) {
      spawn("colour", [this](LoopStats& ls) {
        driver_loop<hal::ColourImage>(
            *slot_by_role["colour"], ls, [this](hal::ColourImage& s) { return colour->read(s, kReadTimeout); },
            [this]() -> hal::ColourImage& { return q_colour_vision->acquire(); },
            [this](hal::ColourImage& img) {
              // second consumer: copy into its own preallocated slot (no allocation)
              q_colour_gesture->acquire() = img;
              q_colour_gesture->publish();
              q_colour_vision->publish();
            });
      });
    }
    if (joints) spawn("joints", [this](LoopStats& ls) { joints_loop(ls); });
  }

  void joints_loop(LoopStats& ls) {
    DriverSlot& d = *slot_by_role["joints"];
    hal::JointStates js{};
    hal::JointCommand cmd{};
    bool have_cmd = false;
    PeriodicTimer timer(std::chrono::milliseconds(settings.daemon.actuator_period_ms));
    const auto read_timeout = std::chrono::milliseconds(settings.daemon.actuator_period_ms);
    driver_loop<hal::JointStates>(
        d, ls,
        [&](hal::JointStates& s) {
          if (gaze_command.update()) {
            cmd = gaze_command.read();
            have_cmd = true;
          }
          if (have_cmd) joints->command(cmd);
          return joints->read(s, read_timeout);
        },
        [&]() -> hal::JointStates& { return js; },
        [&](hal::JointStates& s) {
          joint_history.push(s);
          joints_for_gaze.write(s);
          joints_for_server.write(s);
        });
    // leaving: the actuators hold where they are
    hal::JointCommand hold{};
    hold.header.stamp = hal::Clock::now();
    hold.hold = true;
    joints->command(hold);
    (void)timer;
  }

  // tracker: merges the two laser streams by timestamp, predicts with odometry, runs
  // the detectors and the tracker, publishes tracks and person events.
  void tracker_loop(LoopStats& ls) {
    hal::LaserScan* low = nullptr;
    hal::LaserScan* high = nullptr;
    hal::Time low_pub{}, high_pub{};
    Eigen::Isometry3d odom_T_base = Eigen::Isometry3d::Identity();
    core::people::Detections legs, torsos, legs_base, torsos_base;
    legs.reserve(64);
    torsos.reserve(64);
    legs_base.reserve(64);
    torsos_base.reserve(64);
    people_tracks out;
    out.reserve(kMaxTracks);
    struct Known {
      std::uint32_t id;
      core::people::TrackState state;
      Eigen::Vector2d pos, vel;
      hal::Time stamp;
      bool seen;
    };
    std::vector<Known> known;
    known.reserve(kMaxTracks);
    const Eigen::Isometry3d base_T_low = settings.geometry.laser_low.transform();
    const Eigen::Isometry3d base_T_high = settings.geometry.laser_high.transform();

    auto process = [&](hal::LaserScan* lo, hal::LaserScan* hi) {
      const hal::Time t = lo && hi ? std::max(lo->header.stamp, hi->header.stamp) : lo ? lo->header.stamp
                                                                                       : hi->header.stamp;
      legs_base.clear();
      torsos_base.clear();
      if (lo && leg_detector) {
        legs = leg_detector->detect(*lo);
        core::tracking::to_base(legs, base_T_low, legs_base);
      }
      if (hi) {
        torsos = torso_detector.detect(*hi);
        core::tracking::to_base(torsos, base_T_high, torsos_base);
      }
      // The leg scan itself is evidence too: a standing person whose legs the
      // classifier misses still returns points, and free space removes a stale track.
      tracker.set_leg_scan(lo, base_T_low);
      tracker.update(t, odom_T_base, legs_base, torsos_base);
      VerifiedTrack v;
      while (verification_ring->pop(v)) tracker.on_verified(v.id, v.stamp, v.face_height_m);
      if (viewed_for_tracker.update()) tracker.on_viewed(viewed_for_tracker.read());
      tracker.tracks(out);
      publish_tracks(out, t, known);
    };

    while (!stop_flag.load(std::memory_order_relaxed)) {
      tracker_bell.wait(std::chrono::milliseconds(50));
      const hal::Time t0 = hal::Clock::now();
      ls.beat(t0);
      if (q_odom) {
        while (hal::Odometry* o = q_odom->pop()) {
          odom_T_base = hal::odom_to_base(*o);
          q_odom->release();
        }
      }
      for (;;) {
        if (!low && q_low && (low = q_low->pop())) low_pub = q_low->published_at();
        if (!high && q_high && (high = q_high->pop())) high_pub = q_high->published_at();
        if (!low && !high) break;
        const hal::Time now = hal::Clock::now();
        if (low && high) {
          const auto dt = low->header.stamp - high->header.stamp;
          if (dt < kPairWindow && dt > -kPairWindow) {
            process(low, high);
            q_low->release(), q_high->release();
            low = high = nullptr;
          } else if (dt < hal::Duration::zero()) {
            process(low, nullptr);
            q_low->release();
            low = nullptr;
          } else {
            process(nullptr, high);
            q_high->release();
            high = nullptr;
          }
        } else if (low && (!q_high || now - low_pub > kMergeWait)) {
          process(low, nullptr);
          q_low->release();
          low = nullptr;
        } else if (high && (!q_low || now - high_pub > kMergeWait)) {
          process(nullptr, high);
          q_high->release();
          high = nullptr;
        } else {
          break;  // wait for the other laser
        }
      }
      ls.loop_done(hal::Clock::now() - t0);
    }
  }

  template <class Known>
  void publish_tracks(const people_tracks& tracks, hal::Time t, std::vector<Known>& known) {
    for (auto& k : known) k.seen = false;
    for (const auto& tr : tracks) {
      Known* k = nullptr;
      for (auto& x : known) {
        if (x.id == tr.id) k = &x;
      }
      Event e;
      e.stamp = t;
      e.person_id = tr.id;
      e.x_m = tr.position_odom_m.x();
      e.y_m = tr.position_odom_m.y();
      e.vx_m_s = tr.velocity_odom_m_s.x();
      e.vy_m_s = tr.velocity_odom_m_s.y();
      if (!k) {
        if (known.size() < kMaxTracks) {
          known.push_back({tr.id, tr.state, tr.position_odom_m, tr.velocity_odom_m_s, t, true});
          e.kind = EventKind::kPersonAppeared;
          tracker_events->push(e);
          if (tr.state == core::people::TrackState::kVerified) {
            e.kind = EventKind::kPersonVerified;
            tracker_events->push(e);
          }
        }
        continue;
      }
      k->seen = true;
      k->pos = tr.position_odom_m;
      k->vel = tr.velocity_odom_m_s;
      k->stamp = t;
      if (k->state != tr.state && tr.state == core::people::TrackState::kVerified) {
        e.kind = EventKind::kPersonVerified;
        tracker_events->push(e);
      }
      k->state = tr.state;
    }
    for (const auto& k : known) {
      if (k.seen) continue;
      Event e;
      e.kind = EventKind::kPersonLost;
      e.stamp = t;
      e.person_id = k.id;
      e.x_m = k.pos.x();
      e.y_m = k.pos.y();
      tracker_events->push(e);
    }
    std::erase_if(known, [](const Known& k) { return !k.seen; });
    for (auto* box : {tracks_for_gaze.get(), tracks_for_server.get(), tracks_for_vision.get(), tracks_for_gesture.get()}) {
      box->write_buffer() = tracks;
      box->publish();
    }
  }

  void gaze_loop(LoopStats& ls) {
    PeriodicTimer timer(std::chrono::milliseconds(settings.daemon.gaze_period_ms));
    bool focus_on = false;
    while (!stop_flag.load(std::memory_order_relaxed)) {
      const hal::Time now = hal::Clock::now();
      ls.beat(now);
      if (gaze_params_box.update()) gaze->set_params(gaze_params_box.read());
      LookAt la;
      while (look_at_ring->pop(la)) {
        const hal::Time until = now + hal::from_seconds(la.duration_s);
        if (la.kind == LookAt::Kind::kCancel) gaze->cancel_look_at();
        else if (la.kind == LookAt::Kind::kPerson) gaze->look_at_person(la.person, until);
        else gaze->look_at_point(Eigen::Vector3d(la.point[0], la.point[1], la.point[2]), until);
      }
      const people_tracks& tracks = tracks_for_gaze->latest();
      const hal::Odometry& odom = odom_for_gaze.latest();
      const hal::JointStates& js = joints_for_gaze.latest();
      // gesture focus (odom points, re-expressed in base every step: the robot may move)
      const GestureFocus& f = focus_for_gaze.latest();
      if (f.active && now < f.until) {
        const Eigen::Isometry3d base_T_odom = hal::odom_to_base(odom).inverse();
        gaze->attend_gesture(base_T_odom * f.head_odom_m, base_T_odom * f.hand_odom_m, f.until);
        focus_on = true;
      } else if (focus_on) {
        gaze->clear_gesture_focus();
        focus_on = false;
      }
      const core::gaze::GazeDecision d = gaze->update(now, tracks, js.position_rad, hal::odom_to_base(odom));
      if (d.viewed) viewed_for_tracker.write(*d.viewed);
      if (d.mode == core::gaze::GazeDecision::Mode::kGesture)
        stage_stats.gaze_gesture_steps.fetch_add(1, std::memory_order_relaxed);
      hal::JointCommand& cmd = gaze_command.write_buffer();
      cmd = d.command;
      cmd.header.stamp = now;
      gaze_command.publish();
      ls.loop_done(hal::Clock::now() - now);
      timer.wait(ls);
    }
  }

  static std::vector<core::pointing::Target> pointing_targets(const std::vector<Target>& t) {
    std::vector<core::pointing::Target> out;
    for (const auto& x : t) out.push_back({x.name, x.position_m});
    return out;
  }

  std::array<double, hal::kJointCount> head_at(hal::Time t) {
    auto q = joint_history.at(t);
    return q ? *q : std::array<double, hal::kJointCount>{};
  }

  /// Track nearest to a point (odom, xy), for naming the gesturing person.
  static std::uint32_t nearest_track(const people_tracks& tracks, const Eigen::Vector3d& p) {
    std::uint32_t id = 0;
    double best = 1.0;  // m: farther than this is nobody's gesture
    for (const auto& t : tracks) {
      const double d = (t.position_odom_m - p.head<2>()).norm();
      if (d < best) best = d, id = t.id;
    }
    return id;
  }

  /// --debug-dir file for one gesture event: <dir>/<kind>-<stamp s>-p<person>.png
  std::string debug_path(const char* kind, hal::Time stamp, std::uint32_t person) const {
    char name[96];
    std::snprintf(name, sizeof name, "%s-%.3f-p%u.png", kind, hal::to_seconds(stamp), static_cast<unsigned>(person));
    return (std::filesystem::path(opt.debug_dir) / name).string();
  }

  void gesture_loop(LoopStats& ls) {
    std::vector<Target> tg = targets;
    std::vector<core::pointing::Target> ptg = pointing_targets(tg);
    if (pointing) pointing->set_targets(ptg);
    hal::ColourImage colour_latest;
    colour_latest.bgr.reserve(static_cast<std::size_t>(settings.daemon.queues.max_image_pixels) * 3);
    bool have_colour = false;
    std::unique_ptr<core::showing::ShowingPipeline> next_showing;
    GestureFocus focus;
    hal::Time last_debug{};
    const bool use_eye_hand = settings.pointing.target.use_eye_hand;          // not live
    const double default_head_height_m = settings.gaze.default_head_height_m;  // read once
    while (!stop_flag.load(std::memory_order_relaxed)) {
      gesture_bell.wait(std::chrono::milliseconds(50));
      const hal::Time t0 = hal::Clock::now();
      ls.beat(t0);
      if (targets_for_gesture.take(tg)) {
        ptg = pointing_targets(tg);
        if (pointing) pointing->set_targets(ptg);
      }
      // live parameters: a rebuilt showing stage (between frames; the old one is freed here)
      if (showing_for_gesture.take(next_showing) && next_showing) {
        showing = std::move(next_showing);
        stage_stats.showing_swaps.fetch_add(1, std::memory_order_relaxed);
      }
      if (q_colour_gesture) {
        if (hal::ColourImage* c = q_colour_gesture->pop()) {
          colour_latest = *c;  // copy-assign into reserved buffers
          have_colour = true;
          q_colour_gesture->release();
        }
      }
      hal::TofFrame* f = q_tof ? q_tof->pop() : nullptr;
      bool someone_near = false;
      for (const auto& t : tracks_for_gesture->latest()) someone_near = someone_near || worth_gestures(t);
      if (f && !someone_near) {
        q_tof->release();
        f = nullptr;
        if (focus.active) {
          focus.active = false;
          focus_for_gaze.write(focus);
        }
      }
      if (f) {
        const auto q = head_at(f->header.stamp);
        const Eigen::Isometry3d odom_T_base = hal::odom_to_base(odom_for_gesture.latest());
        const Eigen::Isometry3d base_T_tof = settings.geometry.base_to_tof_optical(q);
        const Eigen::Isometry3d odom_T_tof = odom_T_base * base_T_tof;
        const people_tracks& tracks = tracks_for_gesture->latest();
        std::optional<Eigen::Vector3d> head_odom;
        bool pointing_arm = false;
        Eigen::Vector3d hand_odom = Eigen::Vector3d::Zero();
        if (pointing) {
          auto g = pointing->process(*f, odom_T_tof);
          const core::pointing::FrameResult& fr = pointing->last();
          if (fr.head.valid && !fr.head.stale) head_odom = fr.odom_T_optical * fr.head.centroid.cast<double>();
          if (fr.arm_ok && fr.observation.features.valid) {
            pointing_arm = true;
            hand_odom = fr.observation.hand_m;
            head_odom = fr.observation.head_m;
          }
          if (g) {
            Event e;
            e.kind = EventKind::kPointing;
            e.stamp = g->stamp;
            e.person_id = nearest_track(tracks, g->head_m);
            // matched here with the live max. distance (pointing.target.max_distance_m)
            const auto& ray = use_eye_hand ? g->eye_hand : g->elbow_hand;
            const core::pointing::TargetMatch m =
                core::pointing::match_target(ray, ptg, live.pointing_max_target_m.load(std::memory_order_relaxed));
            e.name.set(m.name);  // "" = no target near the ray (target: null)
            for (const auto& t : tg) {
              if (t.name == m.name) e.x_m = t.position_m.x(), e.y_m = t.position_m.y(), e.z_m = t.position_m.z();
            }
            e.distance_m = m.distance_m;
            e.angle_rad = m.angle_rad;
            e.score = m.found() ? 1 : 0;
            for (int i = 0; i < 3; ++i) {
              e.ray_origin[i] = g->eye_hand.origin_m[i];
              e.ray_dir[i] = g->eye_hand.direction[i];
            }
            gesture_events->push(e);
            if (!opt.debug_dir.empty()) {
              const std::string path = debug_path("pointing", e.stamp, e.person_id);
              if (pointing->write_debug_png(path)) spdlog::info("gesture: debug view {}", path);
              else spdlog::warn("gesture: could not write the debug view {}", path);
            }
          }
          if (spdlog::should_log(spdlog::level::debug) && t0 - last_debug > std::chrono::milliseconds(500)) {
            last_debug = t0;
            spdlog::debug("gesture: pointing head {} (face {}, tracked {}) body {} arm {} phase {} | showing {}",
                          fr.head.valid, fr.head.from_face, fr.head.frames_tracked, fr.body_ok, fr.arm_ok,
                          static_cast<int>(fr.phase), showing && showing->gesture_in_progress());
          }
        }
        if (showing) {
          const Eigen::Isometry3d tof_T_colour = base_T_tof.inverse() * settings.geometry.base_to_colour_optical(q);
          // the head the pointing stage found: the held object must be in front of it
          // (without it the face itself passes for a head-sized shown object)
          if (auto g = showing->process(*f, have_colour ? &colour_latest : nullptr, odom_T_tof, tof_T_colour,
                                        head_odom)) {
            Event e;
            e.kind = EventKind::kShowing;
            e.stamp = g->stamp;
            e.person_id = nearest_track(tracks, g->position_odom_m);
            e.name.set(g->object);
            e.score = g->score;
            e.x_m = g->position_odom_m.x(), e.y_m = g->position_odom_m.y(), e.z_m = g->position_odom_m.z();
            for (int i = 0; i < 3; ++i) e.size_m[i] = g->size_m[i];
            e.distance_m = (odom_T_base.inverse() * g->position_odom_m).head<2>().norm();
            gesture_events->push(e);
            if (!opt.debug_dir.empty()) {
              const std::string path = debug_path("showing", e.stamp, e.person_id);
              bool ok = false;
              try {
                ok = cv::imwrite(path, showing->debug_view());
              } catch (const cv::Exception&) {
              }
              if (ok) spdlog::info("gesture: debug view {}", path);
              else spdlog::warn("gesture: could not write the debug view {}", path);
            }
          }
        }
        // the gaze keeps the face and the hand / object in the ToF view during a gesture
        const bool showing_now = showing && showing->gesture_in_progress() && !showing->gaze_points().empty();
        if (pointing_arm || showing_now) {
          focus.active = true;
          focus.hand_odom_m = pointing_arm ? hand_odom : showing->gaze_points().back();
          if (!head_odom) {
            // no head from the ToF: the nearest track's face (height from verification)
            const std::uint32_t id = nearest_track(tracks, focus.hand_odom_m);
            for (const auto& t : tracks) {
              if (t.id == id)
                head_odom = Eigen::Vector3d(t.position_odom_m.x(), t.position_odom_m.y(),
                                            t.face_height_m > 0 ? t.face_height_m : default_head_height_m);
            }
          }
          focus.head_odom_m = head_odom ? *head_odom : focus.hand_odom_m;
          focus.person = nearest_track(tracks, focus.head_odom_m);
          focus.until = f->header.stamp + kGestureFocusHold;
          focus_for_gaze.write(focus);
          stage_stats.focus_frames.fetch_add(1, std::memory_order_relaxed);
        } else if (focus.active && f->header.stamp > focus.until) {
          focus.active = false;
          focus_for_gaze.write(focus);
        }
        q_tof->release();
      }
      ls.loop_done(hal::Clock::now() - t0);
    }
  }

  void vision_loop(LoopStats& ls) {
    std::vector<core::verify::Verification> found;
    people_tracks seen;  // the tracks the lasers still see (reused buffer)
    hal::Time last_run{};
    while (!stop_flag.load(std::memory_order_relaxed)) {
      vision_bell.wait(std::chrono::milliseconds(100));
      const hal::Time t0 = hal::Clock::now();
      ls.beat(t0);
      if (q_colour_vision) {
        if (hal::ColourImage* img = q_colour_vision->pop()) {
          // Only tracks a laser detected within kVerifyDetectedWithin are searched: a
          // coasting track (a person occluded, or a candidate a chair back started and
          // that dies within max_coast_candidate_s) has no one to verify where it is.
          seen.clear();
          for (const auto& t : tracks_for_vision->latest()) {
            if (t.stamp - t.last_detected <= kVerifyDetectedWithin) seen.push_back(t);
          }
          const double rate = live.verify_rate_hz.load(std::memory_order_relaxed);
          const bool due = rate <= 0 || t0 - last_run >= hal::from_seconds(1.0 / rate);
          if (verifier && !seen.empty() && due) {
            last_run = t0;
            stage_stats.verifier_runs.fetch_add(1, std::memory_order_relaxed);
            const auto q = head_at(img->header.stamp);
            verifier->process(*img, settings.geometry.base_to_colour_optical(q), seen, found);
            for (const auto& v : found) verification_ring->push({v.track_id, img->header.stamp, v.face_height_m});
          }
          q_colour_vision->release();
        }
      }
      ls.loop_done(hal::Clock::now() - t0);
    }
  }

  void watchdog_loop(LoopStats& ls) {
    const auto period = std::chrono::milliseconds(settings.daemon.watchdog_period_ms);
    auto sd_period = watchdog_period();
    auto wd_interval = sd_period ? std::min<hal::Duration>(period, *sd_period / 2) : hal::Duration(period);
    hal::Time next = hal::Clock::now() + wd_interval;
    hal::Time last_status{};
    bool stalled_logged = false;
    while (!stop_flag.load(std::memory_order_relaxed)) {
      const hal::Time now = hal::Clock::now();
      ls.beat(now);
      // rates
      for (auto& d : slots) {
        const std::uint64_t n = d.samples.load(std::memory_order_relaxed);
        if (d.prev_t != hal::Time{}) {
          const double dt = hal::to_seconds(now - d.prev_t);
          if (dt > 0) d.rate_hz = static_cast<double>(n - d.prev_samples) / dt;
        }
        d.prev_samples = n;
        d.prev_t = now;
      }
      // liveness of the real-time loops
      std::string stalled;
      const auto limit = std::chrono::milliseconds(settings.daemon.stall_timeout_ms);
      for (const auto& t : threads) {
        if (!t.spec().realtime_loop || !t.stats().running.load()) continue;
        const hal::Time hb{hal::Duration(t.stats().heartbeat_ns.load(std::memory_order_relaxed))};
        if (now - hb > limit) stalled += (stalled.empty() ? "" : ",") + std::string(t.spec().name);
      }
      if (stalled.empty()) {
        notifier.watchdog();
        stalled_logged = false;
      } else if (!stalled_logged) {
        spdlog::error("watchdog: real-time loop(s) stalled: {}; withholding WATCHDOG=1", stalled);
        notifier.status("stalled: " + stalled);
        stalled_logged = true;
      }
      if (now - last_status > std::chrono::seconds(5)) {
        last_status = now;
        notifier.status(status_line());
      }
      // end of run
      if (opt.duration_s > 0 && now - started_at > hal::from_seconds(opt.duration_s)) finished = true;
      if (ctx.scenario_duration_s > 0 && now > ctx.world_t0 + hal::from_seconds(ctx.scenario_duration_s) &&
          !scenario_end_sent.exchange(true)) {
        Event e;
        e.kind = EventKind::kScenarioEnd;
        e.stamp = now;
        e.name.set(std::filesystem::path(ctx.scenario_path).stem().string());
        watchdog_events->push(e);
        if (opt.exit_at_scenario_end) finished = true;
      }
      const hal::Time end = hal::Clock::now();
      ls.loop_done(end - now);
      if (end > next) {
        ls.overruns.fetch_add(1, std::memory_order_relaxed);
        next = end + wd_interval;
      } else {
        watchdog_bell.wait(next - end);  // rung at stop
        next += wd_interval;
      }
    }
  }

  std::string status_line() {
    int ok = 0, bad = 0;
    for (const auto& d : slots) (d.state.load() == 0 ? ok : bad)++;
    std::size_t persons = 0;
    if (server) persons = server_tracks.size();
    return fmt::format("{} drivers ok, {} degraded/failed; {} clients; {} persons", ok, bad,
                       server ? server->stats().clients.load() : 0, persons);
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
    memory_lock_error = lock_memory(settings.daemon.realtime);
    memory_locked = memory_lock_error.empty() && settings.daemon.realtime == config::RealtimeMode::kEnforce;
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
    server = std::make_unique<CommandServer>(*this, settings.daemon.socket_path, settings.daemon.socket_mode,
                                             listen_fds(), static_cast<std::size_t>(settings.daemon.client_buffer_bytes),
                                             settings.daemon.max_clients, server_bell);
    server->set_idle_timeout(std::chrono::duration_cast<hal::Duration>(
        std::chrono::duration<double>(settings.daemon.client_idle_timeout_s)));
    server->set_console([this](const Event& e) {
      if (!live.print_events.load()) return;
      std::printf("%s\n", to_line(e, origin_t).c_str());
      std::fflush(stdout);
    });
    // consumers first, so the first samples find someone waiting
    spawn("server", [this](LoopStats& ls) { server->run(stop_flag, ls); });
    spawn("tracker", [this](LoopStats& ls) { tracker_loop(ls); });
    spawn("gaze", [this](LoopStats& ls) { gaze_loop(ls); });
    spawn("gesture", [this](LoopStats& ls) { gesture_loop(ls); });
    spawn("vision", [this](LoopStats& ls) { vision_loop(ls); });
    start_driver_threads();
    spawn("watchdog", [this](LoopStats& ls) { watchdog_loop(ls); });
    spdlog::info("attentiond {} running: config {}, socket {}{}, {} devices, realtime {}", ATT_VERSION, config_file,
                 server->path(), server->socket_activated() ? " (socket activation)" : "", slots.size(),
                 memory_locked ? "on" : "off");
    notifier.ready();
    notifier.status(status_line());
  }

  void stop() {
    if (!started) return;
    started = false;
    notifier.stopping();
    spdlog::info("stopping");
    stop_flag = true;
    for (auto* b : {&tracker_bell, &gesture_bell, &vision_bell, &server_bell, &watchdog_bell}) b->ring();
    for (auto& t : threads) t.join();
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

  /// SIGHUP: re-reads the config file, applies the live parameters that changed and
  /// logs which changed and which of those need a restart (they stay at their running
  /// value; `get` marks them pending_restart).
  void reload() {
    try {
      Settings fresh = load_settings(config_file);
      std::lock_guard<std::mutex> l(settings_mutex);
      if (!opt.log_level.empty()) fresh.daemon.log_level = opt.log_level;
      if (opt.print_events >= 0) fresh.daemon.print_events = opt.print_events != 0;
      else if (opt.fake) fresh.daemon.print_events = true;
      const std::vector<std::string> changed = changed_keys(settings.doc, fresh.doc);
      std::vector<std::string> applied, restart;
      for (const auto& k : changed) (is_live_key(k) ? applied : restart).push_back(k);
      apply_changed(fresh, changed);
      settings.doc = fresh.doc;
      for (const auto& k : applied) pending_restart.erase(k);
      for (const auto& k : restart) pending_restart.insert(k);
      spdlog::info("reload: {} re-read; {} changed; applied: [{}]; need a restart: [{}]", config_file, changed.size(),
                   fmt::join(applied, ", "), fmt::join(restart, ", "));
    } catch (const std::exception& e) {
      spdlog::error("reload: {}; keeping the running parameters", e.what());
    }
  }

  // ---------------------------------------------------------- server side ----

  hal::Time origin() const override { return origin_t; }

  std::vector<std::string> ops() const override {
    return {"ping", "status", "persons", "subscribe", "unsubscribe", "look_at", "targets", "get", "set"};
  }

  void drain_events(const std::function<void(const Event&)>& sink) override {
    Event e;
    for (auto* r : {tracker_events.get(), gesture_events.get(), vision_events.get(), watchdog_events.get()}) {
      while (r->pop(e)) sink(e);
    }
    for (auto& d : slots) {
      while (d.events.pop(e)) sink(e);
    }
  }

  json handle(const std::string& op, const json& req) override {
    if (op == "status") return op_status();
    if (op == "persons") return op_persons();
    if (op == "look_at") return op_look_at(req);
    if (op == "targets") return op_targets(req);
    if (op == "get") return op_get(req);
    if (op == "set") return op_set(req);
    throw ApiError("unknown_op", "unknown op '" + op + "' (known: ping, status, persons, subscribe, unsubscribe, "
                                 "look_at, targets, get, set)");
  }

  static json queue_json(const std::string& name, const char* policy, std::size_t depth, const QueueCounters& c) {
    return {{"name", name},       {"policy", policy},       {"depth", depth},      {"pushed", c.pushed},
            {"dropped", c.dropped}, {"skipped", c.skipped}, {"popped", c.popped}};
  }

  json op_status() {
    const hal::Time now = hal::Clock::now();
    json drivers = json::object();
    for (auto& d : slots) {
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
      };
    }
    json queues = json::array();
    auto addq = [&](auto& q) {
      if (q) queues.push_back(queue_json(q->name(), to_string(q->policy()), q->depth(), q->counters()));
    };
    addq(q_low);
    addq(q_high);
    addq(q_odom);
    addq(q_tof);
    addq(q_colour_gesture);
    addq(q_colour_vision);
    queues.push_back(queue_json("tracker->server (events)", "drop-newest", settings.daemon.queues.event_depth,
                                tracker_events->counters()));
    queues.push_back(queue_json("gesture->server (events)", "drop-newest", settings.daemon.queues.event_depth,
                                gesture_events->counters()));
    json th = json::object();
    for (const auto& t : threads) {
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
          {"heartbeat_age_s",
           round3(hal::to_seconds(now - hal::Time(hal::Duration(s.heartbeat_ns.load()))))},
      };
    }
    tracks_for_server->update();
    const auto& ss = server->stats();
    return {
        {"version", ATT_VERSION},
        {"uptime_s", round3(hal::to_seconds(now - started_at))},
        {"mode", opt.fake ? "fake" : "config"},
        {"config", config_file},
        {"scenario", opt.fake ? json(ctx.scenario_path) : json(nullptr)},
        {"realtime",
         {{"mode", settings.daemon.realtime == config::RealtimeMode::kEnforce ? "enforce"
                   : settings.daemon.realtime == config::RealtimeMode::kWarn  ? "warn"
                                                                              : "off"},
          {"memory_locked", memory_locked}}},
        {"persons", tracks_for_server->read().size()},
        {"stages",
         {{"verifier_runs", stage_stats.verifier_runs.load()},
          {"showing_rebuilds", stage_stats.showing_swaps.load()},
          {"gesture_focus_frames", stage_stats.focus_frames.load()},
          {"gaze_gesture_steps", stage_stats.gaze_gesture_steps.load()}}},
        {"drivers", drivers},
        {"queues", queues},
        {"threads", th},
        {"server",
         {{"clients", ss.clients.load()},
          {"connections", ss.connections.load()},
          {"requests", ss.requests.load()},
          {"errors", ss.errors.load()},
          {"events_sent", ss.events_sent.load()},
          {"slow_disconnects", ss.slow_disconnects.load()},
          {"idle_disconnects", ss.idle_disconnects.load()},
          {"refused", ss.refused.load()}}},
    };
  }

  json op_persons() {
    tracks_for_server->update();
    const hal::Time now = hal::Clock::now();
    json arr = json::array();
    for (const auto& t : tracks_for_server->read()) {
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

  static Eigen::Vector3d point3(const json& j, const char* what) {
    if (!j.is_array() || (j.size() != 3 && j.size() != 2)) throw ApiError("bad_args", std::string(what) + " must be [x, y, z] (m)");
    Eigen::Vector3d p(0, 0, kDefaultLookHeight_m);
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_number()) throw ApiError("bad_args", std::string(what) + " must hold numbers");
      p[static_cast<int>(i)] = j[i].get<double>();
      if (!std::isfinite(p[static_cast<int>(i)])) throw ApiError("bad_args", std::string(what) + " must be finite");
    }
    return p;
  }

  json op_look_at(const json& req) {
    LookAt la;
    la.duration_s = live.look_at_duration_s.load();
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
      tracks_for_server->update();
      bool found = false;
      for (const auto& t : tracks_for_server->read()) found = found || t.id == la.person;
      if (!found) throw ApiError("not_found", "no person with id " + std::to_string(la.person));
      result = {{"person", la.person}, {"duration_s", la.duration_s}};
    } else if (req.contains("point")) {
      Eigen::Vector3d p = point3(req["point"], "point");
      const std::string frame = req.value("frame", std::string("odom"));
      if (frame == "base") {
        odom_for_server.update();
        p = hal::odom_to_base(odom_for_server.read()) * p;
      } else if (frame != "odom") {
        throw ApiError("bad_args", "frame must be odom or base");
      }
      la.kind = LookAt::Kind::kPoint;
      la.point[0] = p.x(), la.point[1] = p.y(), la.point[2] = p.z();
      result = {{"point_odom_m", {round3(p.x()), round3(p.y()), round3(p.z())}}, {"duration_s", la.duration_s}};
    } else {
      throw ApiError("bad_args", "look_at needs person: ID, point: [x, y, z] or cancel: true");
    }
    if (!look_at_ring->push(la)) throw ApiError("busy", "gaze command queue full");
    return result;
  }

  json targets_json() const {
    json arr = json::array();
    for (const auto& t : targets) {
      arr.push_back({{"name", t.name}, {"position_m", {t.position_m.x(), t.position_m.y(), t.position_m.z()}}});
    }
    return {{"frame", "odom"}, {"targets", arr}};
  }

  json op_targets(const json& req) {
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
      targets = next;
      targets_for_gesture.post(next);
    }
    return targets_json();
  }

  // live parameters
  static YAML::Node find_node(const YAML::Node& root, const std::string& key) {
    YAML::Node n = YAML::Clone(root);
    std::size_t start = 0;
    while (true) {
      const std::size_t dot = key.find('.', start);
      const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      if (!n.IsMap() || !n[part]) return YAML::Node();
      n = n[part];
      if (dot == std::string::npos) return n;
      start = dot + 1;
    }
  }
  static json scalar_json(const std::string& s) {
    try {
      return json::parse(s);
    } catch (...) {
      return s;
    }
  }

  json value_of(const std::string& key) {
    YAML::Node n = find_node(settings.doc, key);
    if (n && n.IsScalar()) return scalar_json(n.Scalar());
    // not in the file: the schema default
    config::SchemaLog log;
    read_settings(settings.doc, settings.file, &log);
    for (const auto& k : log.keys()) {
      if (k.key == key) return scalar_json(k.default_text);
    }
    throw ApiError("not_found", "no key '" + key + "'");
  }

  /// get: one key, or (no key) every scalar key of the schema with its value, unit and
  /// whether it is live; "live" repeats the live ones as a map {key: value}.
  json op_get(const json& req) {
    std::lock_guard<std::mutex> l(settings_mutex);
    if (!req.contains("key")) {
      config::SchemaLog log;
      read_settings(settings.doc, settings.file, &log);
      const auto flat = flatten(settings.doc);
      json keys = json::array(), live_map = json::object();
      for (const auto& k : log.keys()) {
        if (k.type == "map" || k.key.find('[') != std::string::npos || k.key.rfind("devices", 0) == 0) continue;
        auto it = flat.find(k.key);
        const json v = it != flat.end() ? scalar_json(it->second) : scalar_json(k.default_text);
        const bool lv = is_live_key(k.key);
        json e = {{"key", k.key}, {"value", v}, {"live", lv}, {"unit", k.unit}};
        if (pending_restart.count(k.key)) e["pending_restart"] = true;
        keys.push_back(std::move(e));
        if (lv) live_map[k.key] = v;
      }
      return {{"live", live_map}, {"keys", keys}};
    }
    if (!req["key"].is_string()) throw ApiError("bad_args", "key must be a string");
    const std::string key = req["key"].get<std::string>();
    json r = {{"key", key}, {"value", value_of(key)}, {"live", is_live_key(key)}};
    if (pending_restart.count(key)) r["pending_restart"] = true;
    return r;
  }

  json op_set(const json& req) {
    if (!req.contains("key") || !req["key"].is_string()) throw ApiError("bad_args", "set needs key: \"section.name\"");
    if (!req.contains("value")) throw ApiError("bad_args", "set needs value");
    const std::string key = req["key"].get<std::string>();
    if (!is_live_key(key)) throw ApiError("not_live", "'" + key + "' cannot change while running (restart needed)");
    const json& v = req["value"];
    if (!v.is_primitive() || v.is_null()) throw ApiError("bad_args", "value must be a number, string or bool");
    std::lock_guard<std::mutex> l(settings_mutex);
    YAML::Node doc = YAML::Clone(settings.doc);
    if (!doc || !doc.IsMap()) doc = YAML::Node(YAML::NodeType::Map);
    YAML::Node n = doc;
    std::size_t start = 0;
    std::vector<std::string> parts;
    while (true) {
      const std::size_t dot = key.find('.', start);
      parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    std::function<void(YAML::Node, std::size_t)> assign = [&](YAML::Node node, std::size_t i) {
      if (i + 1 == parts.size()) {
        node[parts[i]] = v.is_string() ? v.get<std::string>() : v.dump();
        return;
      }
      if (!node[parts[i]] || !node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      assign(node[parts[i]], i + 1);
    };
    assign(n, 0);
    Settings s;
    try {
      s = read_settings(YAML::Load(YAML::Dump(doc)), "set", nullptr);
    } catch (const config::ConfigError& e) {
      throw ApiError("bad_args", e.what());
    }
    if (!opt.log_level.empty() && key != "daemon.log_level") s.daemon.log_level = settings.daemon.log_level;
    if (key != "daemon.print_events") s.daemon.print_events = settings.daemon.print_events;  // --fake / --print-events
    try {
      apply_changed(s, {key});
    } catch (const std::exception& e) {
      throw ApiError("failed", std::string("cannot apply ") + key + ": " + e.what());
    }
    settings.doc = doc;
    spdlog::info("set {} = {}", key, v.dump());
    return {{"key", key}, {"value", v}};
  }
};

Daemon::Daemon(const Options& o) : impl_(std::make_unique<Impl>(o)) {}
Daemon::~Daemon() = default;
void Daemon::start() { impl_->start(); }
void Daemon::stop() { impl_->stop(); }
void Daemon::reload() { impl_->reload(); }
bool Daemon::finished() const { return impl_->finished.load(); }
int Daemon::exit_code() const { return impl_->exit_code.load(); }
std::string Daemon::socket_path() const { return impl_->server ? impl_->server->path() : impl_->settings.daemon.socket_path; }

}  // namespace att::daemon
