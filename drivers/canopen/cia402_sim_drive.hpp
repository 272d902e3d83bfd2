#pragma once
// A simulated CiA 402 servo drive on a CanTransport endpoint, at the wire level: the
// master talks to it exactly as to a real drive (same frames on the in-process bus or
// on vcan0). It is the actuator of the daemon's fake mode.
//
// What it implements (CiA 301 / CiA 402 subset, see protocol.hpp and docs/canopen.md):
//   * NMT slave: boot-up on power-on and after reset node / reset communication; states
//     pre-operational / operational / stopped; heartbeat producer (0x1017, ms; 0 = off).
//   * SDO server, expedited only; aborts 0x06020000 (no object), 0x06090011 (no
//     subindex), 0x06010002 (read-only), 0x06070010 (length), 0x06090030 (value range),
//     0x06040041/42 (mapping), 0x08000022 (device state).
//   * PDO comm/mapping objects 0x1400/1401, 0x1600/1601, 0x1800/1801, 0x1A00/1A01 with
//     the CiA 301 remapping rules (disable, sub0 = 0, entries, sub0 = n, enable).
//     TPDOs: transmission type 1..240 (every n-th SYNC) and 254/255 (on change).
//     RPDOs: type 0..240 applied at the next SYNC, 254/255 at once. Only in operational.
//     Defaults (deliberately NOT what the master wants, so the master must remap):
//     TPDO1 0x180+N type 255 = statusword; RPDO1 0x200+N type 255 = controlword;
//     TPDO2 / RPDO2 disabled.
//   * CiA 402 device state machine (transitions 1..16), modes 1 (profile position) and
//     6 (homing, methods 35/37 "current position is home": position := 0x607C).
//   * Profile position: trapezoidal profile (0x6081 velocity, 0x6083/0x6084 accel/decel,
//     clamped to the drive's own maxima), set-point handshake (cw bit 4 / sw bit 12),
//     change immediately (cw bit 5), relative (bit 6), halt (bit 8), target reached
//     (sw bit 10), software limits 0x607D (internal limit sw bit 11).
//   * EMCY on a fault (code, 0x1001 bit 0) and an "error reset" EMCY (code 0) after a
//     successful fault reset.
//   * Heartbeat consumer 0x1016:1 (node << 16 | ms): armed by the first heartbeat of
//     that node; on timeout EMCY 0x8130 and, if the power stage is on, fault (stop).
//   * Fault injection: silent (no answers, no heartbeat: a cut cable), fault with EMCY,
//     sticky fault (fault reset refused), power cycle (encoder and comm reset, not homed).
//
// Time: the drive never reads a clock itself. step(now) drains the endpoint without
// blocking and advances motion and the heartbeat to `now`, so tests drive it in
// simulated time. start() runs the same thing in real time in an own thread
// (hal::Clock, 1 ms steps). All public methods are thread-safe (one mutex).
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "drivers/canopen/can_transport.hpp"
#include "drivers/canopen/protocol.hpp"
#include "hal/time.hpp"

namespace att::drivers::canopen {

struct SimDriveParams {
  std::uint8_t node_id = 1;
  double max_velocity_counts_s = 200000;     ///< drive's own limit, on top of 0x6081
  double max_acceleration_counts_s2 = 800000;
  double quick_stop_decel_counts_s2 = 1000000;
  std::int32_t initial_position_counts = 0;  ///< encoder reading at power-on
  std::uint16_t default_heartbeat_ms = 0;    ///< 0x1017 after reset (0 = off)
  std::uint32_t default_profile_velocity = 20000;
  std::uint32_t default_profile_acceleration = 100000;
};

class Cia402SimDrive {
 public:
  Cia402SimDrive(std::shared_ptr<CanTransport> endpoint, SimDriveParams params);
  ~Cia402SimDrive();
  Cia402SimDrive(const Cia402SimDrive&) = delete;
  Cia402SimDrive& operator=(const Cia402SimDrive&) = delete;

  /// Powers on: sends boot-up, enters pre-operational. Called once (step() does it on
  /// its first call if not done).
  void power_on(hal::Time now);
  /// Drains received frames (non-blocking), advances motion and heartbeat to now.
  void step(hal::Time now);
  /// Real-time mode: own thread, steps every period with hal::Clock. stop() joins.
  /// rt_priority > 0: SCHED_FIFO (best effort; silently stays SCHED_OTHER if denied).
  void start(hal::Duration period = std::chrono::milliseconds(1), int rt_priority = 0);
  void stop();

  // ---- fault injection ----
  void set_silent(bool silent);
  /// Enter fault with an EMCY carrying `code` (e.g. 0x7300 sensor, 0x8611 following error).
  void inject_fault(std::uint16_t code);
  /// A fault reset is refused while sticky (the drive stays in fault).
  void set_sticky_fault(bool sticky);
  /// Power loss and return: encoder reads 0 again, not homed, comm objects reset, boot-up.
  void power_cycle(hal::Time now);
  /// External force moves the physical axis (e.g. a person pushes the head).
  void nudge(double counts);

  // ---- introspection ----
  std::int32_t position_counts() const;  ///< 0x6064
  double velocity_counts_s() const;
  State402 state() const;
  NmtState nmt_state() const;
  bool homed() const;
  std::uint16_t statusword() const;
  std::int8_t mode() const;
  std::uint16_t heartbeat_ms() const;
  std::uint64_t sdo_requests() const;
  std::uint8_t node_id() const { return p_.node_id; }
  /// Highest |velocity| seen while moving (counts/s), for limit tests.
  double peak_velocity_counts_s() const;
  void reset_peak_velocity();

 private:
  struct Obj {
    std::uint32_t value = 0;
    std::uint8_t size = 4;
    bool writable = true;
    bool mappable = false;
  };
  static constexpr std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
    return (static_cast<std::uint32_t>(index) << 8) | sub;
  }

  void reset_communication_locked();
  void reset_application_locked();
  void boot_locked(hal::Time now);
  void handle_locked(const CanFrame& f, hal::Time now);
  void handle_sdo_locked(const SdoMessage& m);
  void handle_sync_locked(hal::Time now);
  void handle_rpdo_locked(int n, const CanFrame& f);
  void apply_rpdo_locked(const std::vector<PdoMapEntry>& map, const std::vector<std::uint32_t>& vals);
  /// 0 on success, else an SDO abort code.
  std::uint32_t write_locked(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                             bool from_pdo);
  std::uint32_t read_locked(std::uint16_t index, std::uint8_t sub, std::uint32_t& value, std::uint8_t& size);
  void refresh_locked();
  void on_controlword_locked(std::uint16_t cw);
  void enter_fault_locked(std::uint16_t code);
  void advance_locked(hal::Time now);
  void integrate_locked(double dt_s);
  void send_tpdo_locked(int n);
  std::vector<PdoMapEntry> mapping_locked(std::uint16_t map_index) const;
  void send_locked(const CanFrame& f);
  std::int32_t reported_locked() const;
  std::int32_t limit_min_locked() const;
  std::int32_t limit_max_locked() const;

  std::shared_ptr<CanTransport> ep_;
  SimDriveParams p_;
  mutable std::mutex m_;
  std::map<std::uint32_t, Obj> od_;

  bool powered_ = false;
  bool silent_ = false;
  bool sticky_ = false;
  NmtState nmt_ = NmtState::kPreOperational;
  State402 state_ = State402::kSwitchOnDisabled;
  std::uint16_t cw_prev_ = 0;
  std::uint16_t sw_extra_ = 0;  ///< bits 10..13 managed by the modes
  bool homed_ = false;
  double phys_counts_ = 0;       ///< physical axis position
  double encoder_offset_ = 0;    ///< reported = phys - offset
  double vel_ = 0;
  double target_ = 0;            ///< in reported counts
  std::optional<double> pending_target_;
  bool moving_ = false;
  double peak_vel_ = 0;
  std::optional<hal::Time> last_advance_;
  std::optional<hal::Time> last_heartbeat_;
  bool consumer_armed_ = false;   ///< 0x1016 heartbeat consumer saw its producer
  hal::Time last_consumer_hb_{};
  std::array<int, 2> sync_count_{};
  std::array<std::optional<CanFrame>, 2> rpdo_pending_;
  std::array<std::optional<CanFrame>, 2> tpdo_last_;
  std::uint64_t sdo_requests_ = 0;

  std::atomic<bool> run_{false};
  std::thread thread_;
};

}  // namespace att::drivers::canopen
