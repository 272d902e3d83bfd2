#pragma once
// Parameters of the CANopen joint bus (bound to YAML in config/bind/canopen.cpp).
// Joint limits are not config keys of this section: they come from the robot geometry
// (hal::RobotGeometry::limits, one source of truth) via apply_geometry().
#include <array>
#include <cstdint>
#include <string>

#include "hal/geometry.hpp"
#include "hal/types.hpp"

namespace att::drivers::canopen {

struct CanopenJointParams {
  int node_id = 1;                 ///< CANopen node-id of the joint's drive (1..127)
  /// Encoder counts per joint radian (gear included); the sign sets the direction.
  /// Default: a 17-bit encoder on the joint output, 2^17 / (2 pi).
  double counts_per_rad = 20860.756;
  double offset_rad = 0.0;         ///< joint angle when the drive reads 0 counts
  double home_rad = 0.0;           ///< joint angle of the pose the head is in at start-up
  // Limits enforced by the master (and written to the drive, 0x607D / 0x6081 / 0x6083).
  double min_rad = -1.0;
  double max_rad = 1.0;
  double max_velocity_rad_s = 1.0;
  double max_acceleration_rad_s2 = 2.0;

  std::int32_t to_counts(double rad) const {
    const double c = (rad - offset_rad) * counts_per_rad;
    return static_cast<std::int32_t>(c < -2.0e9 ? -2.0e9 : (c > 2.0e9 ? 2.0e9 : c));
  }
  double to_rad(std::int32_t counts) const { return static_cast<double>(counts) / counts_per_rad + offset_rad; }
};

struct CanopenParams {
  std::string interface = "can0";      ///< SocketCAN interface (real mode)
  double sync_rate_hz = 100.0;         ///< SYNC / PDO cycle rate
  int heartbeat_producer_ms = 50;      ///< written to each drive's 0x1017
  int heartbeat_timeout_ms = 200;      ///< consumer timeout: no heartbeat this long = drive lost
  double lost_failed_after_s = 1.0;    ///< a drive lost this long turns health from degraded to failed
  int sdo_timeout_ms = 50;             ///< per SDO request
  int sdo_retries = 2;                 ///< then the drive is re-initialised
  int boot_timeout_ms = 1000;          ///< resend NMT reset node if no boot-up within this
  int enable_timeout_ms = 2000;        ///< state machine walk / homing must finish within this
  int max_fault_resets = 3;            ///< fault resets per drive within fault_reset_window_s ...
  double fault_reset_window_s = 60.0;  ///< ... before the drive is parked in fault (health failed)
  /// A drive parked in fault (disabled, health failed "fault persists ...") gets one more
  /// fault reset fault_retry_s later, then at doubling intervals up to fault_retry_max_s,
  /// for as long as it reports the fault; when a reset takes, it is enabled again (and
  /// holds). fault_retry_s = 0: no retries, the drive stays parked until rearm().
  double fault_retry_s = 0.25;
  double fault_retry_max_s = 2.0;
  double command_timeout_s = 0.0;      ///< hold if no command() this long; 0 = off
  int homing_method = 37;              ///< 35 or 37: "current position is home"
  bool home_at_start = true;           ///< home (current position = home_rad) at start-up
  double target_deadband_rad = 1e-4;   ///< smaller target changes send no new set-point
  /// SCHED_FIFO priority of the master's cycle thread (1..99); 0 = inherit the caller's
  /// policy. If it cannot be set (no CAP_SYS_NICE) the thread runs as it is and
  /// CanopenCounters::rt_priority_failed says so.
  int rt_priority = 0;
  /// The master's own heartbeat (0x700 + master_node_id, every master_heartbeat_ms) and
  /// each drive's heartbeat consumer 0x1016 on it: a drive that hears no master for
  /// drive_heartbeat_consumer_ms raises EMCY 0x8130 and faults (stops), so the head also
  /// stops when the master dies or a drive's receive path breaks. 0 = not configured.
  int master_node_id = 127;
  int master_heartbeat_ms = 50;
  int drive_heartbeat_consumer_ms = 250;
  std::array<CanopenJointParams, hal::kJointCount> joints = [] {
    std::array<CanopenJointParams, hal::kJointCount> j{};
    for (std::size_t i = 0; i < j.size(); ++i) j[i].node_id = static_cast<int>(i) + 1;
    return j;
  }();
};

/// Copies the joint limits of the geometry into the params.
inline void apply_geometry(CanopenParams& p, const hal::RobotGeometry& g) {
  for (std::size_t i = 0; i < hal::kJointCount; ++i) {
    p.joints[i].min_rad = g.limits[i].min_rad;
    p.joints[i].max_rad = g.limits[i].max_rad;
    p.joints[i].max_velocity_rad_s = g.limits[i].max_velocity_rad_s;
    p.joints[i].max_acceleration_rad_s2 = g.limits[i].max_acceleration_rad_s2;
  }
}

}  // namespace att::drivers::canopen
