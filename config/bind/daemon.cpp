#include "config/bind/daemon.hpp"

#include <cmath>

namespace att::config {

namespace {

constexpr double kPi = 3.14159265358979323846;

void read_mount(Reader& parent, const std::string& key, const std::string& what, hal::Mount& m) {
  Reader r = parent.child(key, what);
  const auto xyz = r.get_doubles("xyz_m", {m.xyz_m.x(), m.xyz_m.y(), m.xyz_m.z()}, 3, "m",
                                 "translation of " + what + " in its parent frame");
  const auto rpy = r.get_doubles("rpy_rad", {m.rpy_rad.x(), m.rpy_rad.y(), m.rpy_rad.z()}, 3, "rad",
                                 "roll, pitch, yaw of " + what + " (R = Rz*Ry*Rx)");
  for (int i = 0; i < 3; ++i) {
    if (std::abs(rpy[static_cast<std::size_t>(i)]) > 2 * kPi) r.fail("rpy_rad", "angles must lie in [-2pi, 2pi] rad");
  }
  m.xyz_m = {xyz[0], xyz[1], xyz[2]};
  m.rpy_rad = {rpy[0], rpy[1], rpy[2]};
  r.finish();
}

void read_limits(Reader& parent, const std::string& joint, hal::JointLimits& l) {
  Reader r = parent.child(joint, "limits of joint " + joint);
  r.get_interval({"min_rad", l.min_rad, -kPi, kPi, "lower position limit"},
                 {"max_rad", l.max_rad, -kPi, kPi, "upper position limit"}, "rad", /*strict=*/true);
  l.max_velocity_rad_s = r.get_double("max_velocity_rad_s", l.max_velocity_rad_s, 0.01, 20, "rad/s", "velocity limit");
  l.max_acceleration_rad_s2 =
      r.get_double("max_acceleration_rad_s2", l.max_acceleration_rad_s2, 0.01, 100, "rad/s^2", "acceleration limit");
  r.finish();
}

}  // namespace

void read(Reader& r, hal::RobotGeometry& g) {
  read_mount(r, "laser_low", "base -> low laser (legs; paper: 24 cm above the floor)", g.laser_low);
  read_mount(r, "laser_high", "base -> high laser (torsos; paper: approx. 80 cm)", g.laser_high);
  read_mount(r, "torso_yaw", "base -> torso yaw joint frame", g.torso_yaw);
  read_mount(r, "neck_pan", "torso yaw link -> neck pan joint frame", g.neck_pan);
  read_mount(r, "neck_tilt", "neck pan link -> neck tilt joint frame", g.neck_tilt);
  read_mount(r, "colour_camera", "neck tilt link -> colour camera body frame", g.colour_camera);
  read_mount(r, "tof_camera", "neck tilt link -> ToF camera body frame", g.tof_camera);
  Reader lim = r.child("limits", "joint limits, one map per joint");
  for (std::size_t j = 0; j < hal::kJointCount; ++j) read_limits(lim, std::string(hal::kJointNames[j]), g.limits[j]);
  lim.finish();
  r.finish();
}

const std::vector<std::string>& daemon_thread_names() {
  static const std::vector<std::string> names{"laser_low", "laser_high", "tof",  "colour",   "odometry", "joints",
                                              "tracker",   "gesture",    "vision", "gaze", "server",   "watchdog",
                                              "record",    "foxglove",   "ros2"};
  return names;
}

void read(Reader& r, DaemonParams& p) {
  const std::string rt = r.get_string("realtime", "warn",
                                      "enforce: mlockall + SCHED_FIFO or refuse to start (robot); warn: SCHED_FIFO "
                                      "if permitted, else a warning; no mlockall (dev, CI); off: never try",
                                      {"enforce", "warn", "off"});
  p.realtime = rt == "enforce" ? RealtimeMode::kEnforce : rt == "warn" ? RealtimeMode::kWarn : RealtimeMode::kOff;
  p.socket_path = r.get_string("socket", p.socket_path, "command socket path (--socket overrides)");
  if (p.socket_path.empty() || p.socket_path.size() > 100) r.fail("socket", "path must have 1..100 characters");
  p.socket_mode = r.get_int("socket_mode", p.socket_mode, 0, 0777, "", "permissions of the socket file (octal in YAML: 0660)");
  p.max_clients = r.get_int("max_clients", p.max_clients, 1, 1024, "", "simultaneous command clients");
  p.client_buffer_bytes = r.get_int("client_buffer_bytes", p.client_buffer_bytes, 4096, 64 << 20, "B",
                                    "per-client output buffer; a client that lets it fill is disconnected");
  p.client_idle_timeout_s =
      r.get_double("client_idle_timeout_s", p.client_idle_timeout_s, 0.1, 3600, "s",
                    "a connection that sends no request this long is closed (and idle ones give way when full)");
  p.event_history = r.get_int("event_history", p.event_history, 0, 1000000, "",
                              "events the server keeps so a reconnecting client can catch up (subscribe since)");
  p.watchdog_period_ms =
      r.get_int("watchdog_period_ms", p.watchdog_period_ms, 10, 10000, "ms", "liveness check and WATCHDOG=1 period");
  p.stall_timeout_ms = r.get_int("stall_timeout_ms", p.stall_timeout_ms, 50, 60000, "ms",
                                 "a real-time loop without a heartbeat this long counts as stalled (no WATCHDOG=1)");
  p.stale_after_ms =
      r.get_int("stale_after_ms", p.stale_after_ms, 10, 60000, "ms", "a driver without samples this long is degraded");
  p.stale_after_periods = r.get_double("stale_after_periods", p.stale_after_periods, 0, 1000, "",
                                       "... or without samples for this many of its measured sample periods, if "
                                       "that is shorter (0 = off; the robot config: 1.5)");
  p.fault_log_interval_ms = r.get_int("fault_log_interval_ms", p.fault_log_interval_ms, 0, 600000, "ms",
                                      "repeated identical faults are logged at most once per interval");
  p.gaze_period_ms = r.get_int("gaze_period_ms", p.gaze_period_ms, 5, 1000, "ms", "gaze scheduler period");
  p.actuator_period_ms =
      r.get_int("actuator_period_ms", p.actuator_period_ms, 1, 1000, "ms", "joint bus read timeout / command period");
  p.look_at_duration_s = r.get_double("look_at_duration_s", p.look_at_duration_s, 0.1, 600, "s",
                                      "default duration of a look_at override (live)");
  p.log_level = r.get_string("log_level", p.log_level, "spdlog level (live)",
                             {"trace", "debug", "info", "warn", "error", "critical", "off"});
  p.print_events = r.get_bool("print_events", p.print_events, "print perception events on stdout (--fake sets it)");

  Reader q = r.child("queues", "queue depths and slot preallocation");
  auto& Q = p.queues;
  Q.laser_depth = q.get_int("laser_depth", Q.laser_depth, 1, 64, "slots", "laser -> tracker (drop newest when full)");
  Q.odom_depth = q.get_int("odom_depth", Q.odom_depth, 1, 256, "slots", "odometry -> tracker (drop newest when full)");
  Q.tof_depth = q.get_int("tof_depth", Q.tof_depth, 1, 16, "slots", "ToF -> gesture (consumer skips to latest)");
  Q.colour_depth =
      q.get_int("colour_depth", Q.colour_depth, 1, 16, "slots", "colour -> gesture / verification (skip to latest)");
  Q.event_depth = q.get_int("event_depth", Q.event_depth, 8, 65536, "events", "per thread -> server (drop newest)");
  Q.max_laser_beams =
      q.get_int("max_laser_beams", Q.max_laser_beams, 16, 1 << 16, "beams", "scan slots are reserved to this size");
  Q.max_image_pixels = q.get_int("max_image_pixels", Q.max_image_pixels, 64, 4096 * 4096, "px",
                                 "image slots are reserved to this size");
  q.finish();

  Reader t = r.child("threads", "per-thread overrides of the thread table: {priority, cpu}");
  for (const auto& name : daemon_thread_names()) {
    if (!t.has(name)) {
      // declare for the schema without materialising an entry
      Reader c = t.child(name, "overrides for thread " + name);
      c.get_int("priority", -1, -1, 99, "", "SCHED_FIFO priority (-1 = table default)");
      c.get_int("cpu", -2, -2, 1023, "", "CPU to pin to (-2 = table default, -1 = any)");
      continue;
    }
    Reader c = t.child(name, "overrides for thread " + name);
    ThreadOverride o;
    o.priority = c.get_int("priority", -1, -1, 99, "", "SCHED_FIFO priority (-1 = table default)");
    o.cpu = c.get_int("cpu", -2, -2, 1023, "", "CPU to pin to (-2 = table default, -1 = any)");
    c.finish();
    p.threads[name] = o;
  }
  t.finish();
  r.finish();
}

}  // namespace att::config
