#include "config/bind/canopen.hpp"

namespace att::config {

void read(Reader& r, drivers::canopen::CanopenParams& p) {
  p.interface = r.get_string("interface", p.interface, "SocketCAN interface of the head drives (real mode)");
  p.sync_rate_hz = r.get_double("sync_rate_hz", p.sync_rate_hz, 1, 1000, "Hz", "SYNC / PDO cycle rate");
  p.heartbeat_producer_ms = r.get_int("heartbeat_producer_ms", p.heartbeat_producer_ms, 1, 65535, "ms",
                                      "heartbeat period written to each drive (0x1017)");
  p.heartbeat_timeout_ms = r.get_int("heartbeat_timeout_ms", p.heartbeat_timeout_ms, 2, 65535, "ms",
                                     "no heartbeat this long = drive lost (hold, health degraded)");
  p.lost_failed_after_s = r.get_double("lost_failed_after_s", p.lost_failed_after_s, 0, 3600, "s",
                                       "a drive lost this long turns health to failed");
  p.sdo_timeout_ms = r.get_int("sdo_timeout_ms", p.sdo_timeout_ms, 1, 10000, "ms", "SDO response timeout");
  p.sdo_retries = r.get_int("sdo_retries", p.sdo_retries, 0, 10, "", "SDO retries before the drive is re-initialised");
  p.boot_timeout_ms = r.get_int("boot_timeout_ms", p.boot_timeout_ms, 10, 60000, "ms",
                                "resend NMT reset node if no boot-up within this");
  p.enable_timeout_ms = r.get_int("enable_timeout_ms", p.enable_timeout_ms, 10, 60000, "ms",
                                  "CiA 402 enable walk / homing must finish within this");
  p.max_fault_resets = r.get_int("max_fault_resets", p.max_fault_resets, 0, 100, "",
                                 "fault resets per drive within fault_reset_window_s before giving up");
  p.fault_reset_window_s = r.get_double("fault_reset_window_s", p.fault_reset_window_s, 0, 86400, "s",
                                        "window for max_fault_resets");
  p.fault_retry_s = r.get_double("fault_retry_s", p.fault_retry_s, 0, 3600, "s",
                                 "a drive parked in fault: first further reset after this, 0 = none until rearm");
  p.fault_retry_max_s = r.get_double("fault_retry_max_s", p.fault_retry_max_s, 0, 3600, "s",
                                     "longest interval of those resets (the interval doubles up to it)");
  p.command_timeout_s = r.get_double("command_timeout_s", p.command_timeout_s, 0, 60, "s",
                                     "hold if no joint command this long (0 = off)");
  p.homing_method = r.get_int("homing_method", p.homing_method, 35, 37, "",
                              "CiA 402 homing method: 35 or 37 = current position is home");
  if (p.homing_method == 36) r.fail("homing_method", "must be 35 or 37");
  p.home_at_start = r.get_bool("home_at_start", p.home_at_start, "home at start-up (the start pose is home_rad)");
  p.target_deadband_rad = r.get_double("target_deadband_rad", p.target_deadband_rad, 0, 0.1, "rad",
                                       "target changes below this send no new set-point");
  p.rt_priority = r.get_int("rt_priority", p.rt_priority, 0, 99, "",
                            "SCHED_FIFO priority of the master's cycle thread (0 = inherit)");
  p.master_node_id = r.get_int("master_node_id", p.master_node_id, 1, 127, "",
                               "node-id of the master's own heartbeat (0x700 + id)");
  p.master_heartbeat_ms = r.get_int("master_heartbeat_ms", p.master_heartbeat_ms, 0, 65535, "ms",
                                    "period of the master's heartbeat (0 = none)");
  p.drive_heartbeat_consumer_ms = r.get_int("drive_heartbeat_consumer_ms", p.drive_heartbeat_consumer_ms, 0, 65535, "ms",
                                            "drives fault (stop) when the master's heartbeat is missing this long (0x1016; 0 = off)");
  Reader joints = r.child("joints", "per-joint drive settings: torso_yaw, neck_pan, neck_tilt");
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    auto& a = p.joints[j];
    Reader jr = joints.child(std::string(hal::kJointNames[j]), "drive of this joint");
    a.node_id = jr.get_int("node_id", a.node_id, 1, 127, "", "CANopen node-id");
    a.counts_per_rad = jr.get_double("counts_per_rad", a.counts_per_rad, -1e9, 1e9, "1/rad",
                                     "encoder counts per joint radian (gear included); sign = direction");
    if (a.counts_per_rad == 0) jr.fail("counts_per_rad", "must not be 0");
    a.offset_rad = jr.get_double("offset_rad", a.offset_rad, -10, 10, "rad", "joint angle at 0 counts");
    a.home_rad = jr.get_double("home_rad", a.home_rad, -10, 10, "rad", "joint angle of the start-up pose (homing)");
    jr.finish();
  }
  joints.finish();
  r.finish();
}

}  // namespace att::config
