#pragma once
// attentiond's runtime: builds the devices from the config through the driver
// registry, the queues and latest-value boxes between threads, and runs the thread
// table (docs/architecture.md). Lifecycle, driven by main() (which owns the signals):
//
//   Daemon d(options);   // config loaded and validated, devices constructed;
//                        // ConfigError / runtime_error stop the start
//   d.start();           // configure + start devices, threads, socket; READY=1
//   ... d.finished() / d.reload() (SIGHUP) ...
//   d.stop();            // STOPPING=1, actuators told to hold, threads joined,
//                        // socket removed; well under a second
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/src/reader.hpp"

namespace att::daemon {

class Sink;

struct Options {
  std::string config_path;   ///< "" = default_config(fake)
  bool fake = false;         ///< every device on simulated hardware
  std::string scenario;      ///< --scenario (fake mode), "" = config / demo
  std::string socket_path;   ///< --socket, "" = config
  double duration_s = 0;     ///< --duration: finished() after this long (0 = never)
  bool exit_at_scenario_end = false;  ///< --once: finished() when the scenario ends
  bool ros2 = false;         ///< --ros2: the ros2 sink on (docs/ros2.md)
  int print_events = -1;     ///< -1 = config (fake mode: on), 0 / 1 = override
  std::string log_level;     ///< "" = config
  std::string debug_dir;     ///< --debug-dir: a PNG debug view per gesture event ("" = off)
  std::string foxglove;      ///< --foxglove ADDR:PORT: the live view on (overrides foxglove.address/port)
  std::string record_path;   ///< --record: MCAP recording from the start ("" = config record.path)
  std::string replay_path;   ///< --replay: every device replays this MCAP file (docs/recording.md)
  config::SchemaLog* schema = nullptr;  ///< records every key (--print-schema)
  /// Sinks beyond those the settings turn on (tests, embedding): made at construction,
  /// after the configured ones (daemon/sinks/sink.hpp).
  std::vector<std::function<std::unique_ptr<Sink>()>> extra_sinks;
};

/// One edge of the wiring (docs/architecture.md, "Thread edges"): what the daemon built.
struct WiringEdge {
  std::string from, to;  ///< thread / stage names ("output": the output stream)
  std::string primitive;
  std::string policy;
};

class Daemon {
 public:
  explicit Daemon(const Options& o);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  void start();
  void stop();
  /// SIGHUP: re-reads the config file and applies the live parameters. Errors are
  /// logged and the running parameters kept.
  void reload();
  /// --duration elapsed or (with --once) the scenario ended, or a fatal fault.
  bool finished() const;
  int exit_code() const;
  /// The socket path in use.
  std::string socket_path() const;
  /// Every edge between the threads, in the order it was built (--print-wiring).
  const std::vector<WiringEdge>& wiring() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace att::daemon
