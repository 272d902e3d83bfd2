#pragma once
// CANopen master for the three head drives (torso yaw, neck pan, neck tilt), behind
// hal::JointBus.
//
// Per drive (node-ids from the params), the master:
//   1. sends NMT reset node and waits for the boot-up (resent every boot_timeout_ms);
//   2. configures by SDO in pre-operational: checks 0x1000, remaps TPDO1 = statusword +
//      position actual (SYNC, type 1) and RPDO1 = controlword + target position (type
//      255), sets heartbeat 0x1017, software limits 0x607D, profile velocity /
//      acceleration / deceleration, homing method and home offset; then NMT start;
//   3. walks the CiA 402 state machine to Operation enabled through RPDO1 (fault reset
//      with a bit-7 edge, shutdown, switch on, enable operation), watching TPDO1;
//   4. homes (mode 6, "current position is home": the pose at start is home_rad), then
//      switches to profile position (mode 1) and follows the commanded targets with the
//      set-point handshake (cw bit 4 + bit 5 "change immediately" / sw bit 12).
// Every cycle (sync_rate_hz, default 100 Hz) it publishes the JointStates latched by the
// previous SYNC, sends RPDO1 to each enabled drive, then SYNC.
//
// Safety, whatever command() asks:
//   * targets are clamped to [min_rad, max_rad] and speeds to max_velocity_rad_s (also
//     written to the drive as 0x607D / 0x6081, so the drive enforces them as well);
//   * HOLD: unless all three drives are running and the bus is fine, every drive that
//     can still be commanded holds where it is; after a hold ends, the head moves only
//     on a command newer than the end of the hold (a stale target never starts a move);
//   * a JointCommand with hold = true, a NaN target, or (if command_timeout_s > 0) no
//     command for that long also holds.
// Faults: heartbeat lost (consumer timeout), SDO timeouts, EMCY, fault state, bus-off:
// health() kDegraded / kFailed with the joint and reason; counters; recovery: fault
// reset (at most max_fault_resets per window), re-enable, re-init (and re-home at the
// last known position if the drive rebooted) when a lost drive reappears. A fault that
// outlasts those resets parks the drive (disabled, kFailed "fault persists after N
// resets (last EMCY ...)"); it gets one more reset after fault_retry_s, then at doubling
// intervals up to fault_retry_max_s, and is enabled again (holding) once a reset takes,
// i.e. once the drive no longer reports the fault. rearm() (any thread) ends every
// kFailed state at the next cycle: a parked drive is reset at once with its resets
// counted afresh, a drive failed for another reason (SDO abort, homing) is initialised
// again from NMT reset.
//
// Threads: start() starts the master's own cycle thread ("canopen-master"), which alone
// touches the transport and the per-drive state; it waits for frames until the next
// cycle deadline and then std::this_thread::sleep_until(deadline) (absolute deadlines,
// no drift; overruns are counted). command() / read() / health() / counters() may be
// called from any thread (short mutex sections, no allocation on the cycle path after
// start; the cycle only try_locks the command box). With rt_priority > 0 the cycle
// thread is SCHED_FIFO; a caller of read() should then run real-time too (the publish
// step takes the output mutex), as the daemon's actuator thread does. Tests use start_stepped() + step(now) instead: no thread, simulated time.
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "drivers/canopen/can_transport.hpp"
#include "drivers/canopen/params.hpp"
#include "drivers/canopen/protocol.hpp"
#include "hal/device.hpp"

namespace att::drivers::canopen {

enum class LinkState : std::uint8_t { kWaitBoot, kConfigure, kEnable, kHoming, kRunning, kFaultReset, kLost, kFailed };
const char* to_string(LinkState s);

struct CanopenCounters {
  std::uint64_t cycles = 0;
  std::uint64_t sync_sent = 0;
  std::uint64_t tpdo_received = 0;
  std::uint64_t rpdo_sent = 0;
  std::uint64_t sdo_requests = 0;
  std::uint64_t sdo_timeouts = 0;
  std::uint64_t sdo_aborts = 0;
  std::uint64_t emcy = 0;
  std::uint64_t heartbeat_losses = 0;
  std::uint64_t fault_resets = 0;
  std::uint64_t bus_off_events = 0;
  std::uint64_t reinits = 0;        ///< a lost / rebooted drive configured again
  std::uint64_t tx_errors = 0;
  std::uint64_t targets_clamped = 0;
  std::uint64_t bad_commands = 0;   ///< NaN / inf targets
  std::uint64_t cycle_overruns = 0; ///< a cycle started more than one period late
  std::uint64_t states_published = 0;
  std::int64_t last_lateness_ns = 0;  ///< cycle start - deadline, last cycle
  std::int64_t max_lateness_ns = 0;
  bool rt_priority_failed = false;    ///< rt_priority was asked for but not granted
};

struct DriveStatus {
  LinkState link = LinkState::kWaitBoot;
  NmtState nmt = NmtState::kBootUp;
  State402 state = State402::kUnknown;
  std::uint16_t statusword = 0;
  std::int32_t position_counts = 0;
  bool position_valid = false;
  bool homed = false;
  std::uint16_t last_emcy_code = 0;
  std::string reason;  ///< last problem, "" if none
};

class CanopenMaster final : public hal::JointBus {
 public:
  CanopenMaster(CanopenParams params, std::shared_ptr<CanTransport> transport);
  ~CanopenMaster() override;

  // hal::JointBus
  void configure() override;  ///< validates the params (throws std::runtime_error)
  void start() override;      ///< starts the cycle thread
  void stop() override;       ///< joins it; drives are left holding (RPDOs stop)
  hal::Health health() const override { return health_.get(); }
  hal::DriverCounters counters() const override;
  std::string driver_name() const override { return "canopen"; }
  void command(const hal::JointCommand& cmd) override;
  hal::ReadStatus read(hal::JointStates& out, hal::Duration timeout) override;

  // Stepped mode (no thread): start_stepped(t0), then step(now) with now increasing
  // (e.g. every 1 ms of simulated time); a cycle runs whenever its deadline is due.
  void start_stepped(hal::Time now);
  void step(hal::Time now);

  /// Re-arms every failed drive at the next cycle (see the header comment); returns how
  /// many were failed at the last cycle.
  int rearm() override;

  CanopenCounters canopen_counters() const;
  DriveStatus drive_status(std::size_t joint) const;
  bool all_running() const;
  /// Latest published states without blocking (nullopt before the first cycle).
  std::optional<hal::JointStates> latest() const;
  const CanopenParams& params() const { return p_; }
  /// Called at the end of every cycle, in the cycle thread (e.g. to step simulated
  /// drives in lockstep). Set before start().
  void set_cycle_hook(std::function<void(hal::Time)> hook) { hook_ = std::move(hook); }

 private:
  struct SdoJob {
    bool write = true;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint32_t value = 0;
    std::uint8_t size = 4;
    bool required = true;
    std::uint32_t expect_mask = 0;  ///< reads: (value & mask) must equal expect (0 = no check)
    std::uint32_t expect = 0;
  };
  struct Link {
    std::size_t joint = 0;
    std::uint8_t node = 0;
    LinkState st = LinkState::kWaitBoot;
    hal::Time since{};
    std::deque<SdoJob> sdo;
    bool sdo_busy = false;
    hal::Time sdo_sent{};
    int sdo_tries = 0;
    bool hb_seen = false;
    hal::Time last_hb{};
    bool boot_seen = false;
    NmtState nmt = NmtState::kBootUp;
    hal::Time nmt_reset_sent{};
    bool sw_valid = false;
    std::uint16_t sw = 0;
    bool pos_valid = false;
    std::int32_t pos = 0;
    std::int32_t prev_pos = 0;
    bool prev_valid = false;
    hal::Time last_tpdo{};
    bool fresh = false;           ///< TPDO received since the last SYNC
    std::uint16_t cw = 0;
    std::int32_t target = 0;      ///< counts sent in RPDO1
    std::int32_t setpoint = 0;    ///< last set-point given with bit 4
    bool setpoint_valid = false;
    bool setpoint_pending = false;
    int setpoint_wait = 0;
    int phase = 0;                ///< sub-step within a state
    int phase_cycles = 0;
    bool need_home = true;
    std::int32_t home_offset = 0;
    bool homed = false;
    bool ever_running = false;
    std::uint32_t profile_velocity = 0;  ///< last value written to 0x6081
    int fault_resets = 0;
    hal::Time fault_window_start{};
    bool parked = false;          ///< kFailed because a fault persisted: resets retried
    hal::Time retry_at{};         ///< next reset of a parked drive
    double retry_delay_s = 0;     ///< its interval (0 = not parked in this window yet)
    std::uint16_t last_emcy = 0;
    std::string reason;
  };

  void cycle(hal::Time now);
  void handle(const CanFrame& f, hal::Time now);
  void supervise(Link& l, hal::Time now);
  void run_link(Link& l, hal::Time now, bool follow, const hal::JointCommand& cmd);
  void pump_sdo(Link& l, hal::Time now);
  void enter(Link& l, LinkState s, hal::Time now, std::string reason = {});
  void queue_configuration(Link& l);
  void park(Link& l, hal::Time now);
  void schedule_retry(Link& l, hal::Time now);
  void apply_rearm(hal::Time now);
  void update_health(hal::Time now);
  void publish(hal::Time stamp);
  void send(const CanFrame& f);
  void thread_main();

  CanopenParams p_;
  std::shared_ptr<CanTransport> t_;
  hal::Duration period_;
  std::array<Link, hal::kJointCount> links_{};
  bool bus_off_ = false;
  bool hold_ = true;             ///< cycle thread only
  std::uint64_t hold_end_cmd_seq_ = 0;
  hal::Time next_cycle_{};
  hal::Time last_sync_{};
  hal::Time last_master_hb_{};
  bool stepped_ = false;
  bool started_ = false;
  std::uint32_t health_sig_ = 0xFFFFFFFF;
  std::function<void(hal::Time)> hook_;

  // command box (any thread -> cycle thread)
  mutable std::mutex cmd_m_;
  hal::JointCommand cmd_{};
  std::uint64_t cmd_seq_ = 0;
  hal::Time cmd_time_{};
  hal::JointCommand cmd_snap_{};  // cycle thread's copy
  std::uint64_t cmd_seq_snap_ = 0;
  hal::Time cmd_time_snap_{};

  // published state (cycle thread -> readers)
  mutable std::mutex out_m_;
  std::condition_variable out_cv_;
  hal::JointStates out_{};
  std::uint64_t out_seq_ = 0;
  std::uint64_t seq_ = 0;
  std::array<DriveStatus, hal::kJointCount> status_{};  // snapshot, under out_m_
  CanopenCounters c_snap_{};                            // snapshot, under out_m_

  CanopenCounters c_{};  // cycle thread only

  hal::HealthCell health_;
  std::atomic<bool> run_{false};
  std::atomic<bool> rearm_{false};
  std::atomic<int> failed_links_{0};
  std::thread thread_;
};

}  // namespace att::drivers::canopen
