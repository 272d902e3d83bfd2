#pragma once
// Config binding of the daemon's own sections: robot geometry (hal::RobotGeometry),
// real-time settings, the command socket, queue depths and the per-thread table
// overrides. Everything else (drivers, algorithm thresholds) is bound by its owner.
#include <map>
#include <string>

#include "config/src/reader.hpp"
#include "hal/geometry.hpp"

namespace att::config {

/// Real-time policy: enforce = mlockall + SCHED_FIFO, any failure stops the start;
/// warn = try, log a warning and run with normal scheduling on failure (dev machines,
/// CI); off = never try.
enum class RealtimeMode { kEnforce, kWarn, kOff };

struct ThreadOverride {
  int priority = -1;  ///< -1 = the thread table's default
  int cpu = -2;       ///< -2 = table default, -1 = any CPU, >= 0 = pin
};

struct QueueParams {
  int laser_depth = 4;    ///< slots per laser -> tracker queue
  int odom_depth = 16;    ///< odometry -> tracker
  int tof_depth = 3;      ///< ToF -> gesture
  int colour_depth = 2;   ///< colour -> gesture and colour -> verification (each)
  int event_depth = 256;  ///< per producing thread -> command server
  int max_laser_beams = 2048;      ///< preallocation of scan slots
  int max_image_pixels = 640 * 480;  ///< preallocation of image slots
};

struct DaemonParams {
  RealtimeMode realtime = RealtimeMode::kWarn;
  std::string socket_path = "/run/attentiond/attentiond.sock";
  int socket_mode = 0660;            ///< octal permissions of the socket file
  int max_clients = 32;
  int client_buffer_bytes = 1 << 20;  ///< bounded output buffer per client
  double client_idle_timeout_s = 5.0;  ///< a connection without any request is closed after this
  int event_history = 1024;            ///< event lines kept for `subscribe since`
  int watchdog_period_ms = 500;       ///< liveness check period; sd_notify WATCHDOG=1 cadence
  int stall_timeout_ms = 2000;        ///< a real-time loop silent longer than this = stalled
  int stale_after_ms = 500;           ///< a driver without samples this long is degraded
  double stale_after_periods = 0;     ///< ... or this many of its sample periods, if shorter (0 = off)
  int fault_log_interval_ms = 5000;   ///< rate limit for repeated fault messages
  int gaze_period_ms = 20;
  int actuator_period_ms = 10;
  double look_at_duration_s = 5.0;    ///< how long a look_at overrides the gaze scheduler
  std::string log_level = "info";
  bool print_events = false;          ///< print perception events on stdout (--fake sets it)
  QueueParams queues;
  std::map<std::string, ThreadOverride> threads;  ///< by thread name
};

/// Reads `geometry:` into g (defaults are hal::RobotGeometry's).
void read(Reader& r, hal::RobotGeometry& g);
/// Reads `daemon:` into p.
void read(Reader& r, DaemonParams& p);

/// Thread names the `daemon.threads` map accepts (the thread table's names).
const std::vector<std::string>& daemon_thread_names();

}  // namespace att::config
