#pragma once
// Live parameters: the running Settings, the `get` / `set` operations and SIGHUP's
// reload, and the one parameter box per stage through which a changed value reaches
// the thread that owns it (docs/architecture.md, "Live parameters"). Every write goes
// through this class under its mutex (the server thread's set, the main thread's
// reload), so each box has one writer at a time; no lock is taken on a real-time path.
#include <atomic>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/showing/showing_pipeline.hpp"
#include "daemon/daemon.hpp"
#include "daemon/queue.hpp"
#include "daemon/settings.hpp"
#include "daemon/stages/driver.hpp"
#include "daemon/stages/gaze.hpp"
#include "daemon/stages/gesture.hpp"
#include "daemon/stages/vision.hpp"

namespace att::daemon {

/// The command socket's own live values (read by the server thread).
struct SocketParams {
  std::atomic<double> look_at_duration_s{5.0};
  std::atomic<bool> print_events{false};
};

/// Every stage's parameter box.
struct ParamBoxes {
  GazeStage::Params gaze;          ///< gaze.* (GazeScheduler::set_params before the next step)
  GestureStage::Params gesture;    ///< pointing.target.max_distance_m
  VisionStage::Params vision;      ///< verify.rate_hz
  DriverParams drivers;            ///< daemon.stale_after_ms, daemon.fault_log_interval_ms
  SocketParams socket;             ///< daemon.look_at_duration_s, daemon.print_events
  /// showing.segment / track / recognise: the core class has no setters, so a new
  /// pipeline is built here (loads the database) and swapped in by the gesture thread.
  Mailbox<std::unique_ptr<core::showing::ShowingPipeline>> showing;
};

class LiveSettings {
 public:
  /// settings: the running settings (kept current here); the boxes get every live value.
  LiveSettings(Settings& settings, ParamBoxes& boxes, const Options& opt, std::string config_file);
  /// Set once the showing stage exists (a `set showing.*` then rebuilds it).
  void set_showing_enabled(bool on) { showing_enabled_ = on; }

  /// The `get` / `set` operations (server thread). Throw ApiError.
  nlohmann::json get(const nlohmann::json& req);
  nlohmann::json set(const nlohmann::json& req);
  /// SIGHUP (main thread): re-reads the config file, applies the live keys that changed
  /// and logs which need a restart. Errors are logged; the running values stay.
  void reload();

 private:
  void apply_live(const Settings& s);
  void apply_changed(const Settings& fresh, const std::vector<std::string>& changed);
  nlohmann::json value_of(const std::string& key);

  Settings& settings_;
  ParamBoxes& boxes_;
  const Options& opt_;
  std::string config_file_;
  bool showing_enabled_ = false;
  std::mutex mutex_;                       // settings_.doc and the boxes' writers
  std::set<std::string> pending_restart_;  // changed in the file by SIGHUP, not applied
};

}  // namespace att::daemon
