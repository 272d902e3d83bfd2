#include "drivers/canopen/master.hpp"

#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

namespace att::drivers::canopen {

namespace {
constexpr int kSetpointAckCycles = 20;  // give up waiting for sw bit 12 after this
constexpr double kVelocityRewriteRatio = 0.02;

std::string hex(std::uint32_t v, int width) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%0*X", width, static_cast<unsigned>(v));
  return b;
}
std::string fmt_seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}

std::string joint_name(std::size_t j) { return std::string(hal::kJointNames[j]); }
}  // namespace

const char* to_string(LinkState s) {
  switch (s) {
    case LinkState::kWaitBoot: return "waiting for boot-up";
    case LinkState::kConfigure: return "configuring";
    case LinkState::kEnable: return "enabling";
    case LinkState::kHoming: return "homing";
    case LinkState::kRunning: return "running";
    case LinkState::kFaultReset: return "fault reset";
    case LinkState::kLost: return "lost";
    case LinkState::kFailed: return "failed";
  }
  return "?";
}

CanopenMaster::CanopenMaster(CanopenParams params, std::shared_ptr<CanTransport> transport)
    : p_(std::move(params)), t_(std::move(transport)) {
  if (!t_) throw std::runtime_error("canopen: no CAN transport");
  configure();
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    links_[j].joint = j;
    links_[j].node = static_cast<std::uint8_t>(p_.joints[j].node_id);
    links_[j].home_offset = p_.joints[j].to_counts(p_.joints[j].home_rad);
    links_[j].need_home = p_.home_at_start;
  }
  health_.set(hal::HealthState::kDegraded, "starting");
}

CanopenMaster::~CanopenMaster() { stop(); }

void CanopenMaster::configure() {
  auto bad = [](const std::string& w) { throw std::runtime_error("canopen: " + w); };
  if (!(p_.sync_rate_hz >= 1 && p_.sync_rate_hz <= 1000)) bad("sync_rate_hz must be in [1, 1000]");
  period_ = std::chrono::duration_cast<hal::Duration>(std::chrono::duration<double>(1.0 / p_.sync_rate_hz));
  if (p_.heartbeat_producer_ms <= 0 || p_.heartbeat_timeout_ms <= p_.heartbeat_producer_ms) {
    bad("heartbeat_timeout_ms must exceed heartbeat_producer_ms > 0");
  }
  if (p_.homing_method != 35 && p_.homing_method != 37) bad("homing_method must be 35 or 37");
  if (p_.rt_priority < 0 || p_.rt_priority > 99) bad("rt_priority must be in [0, 99]");
  if (p_.master_node_id < 1 || p_.master_node_id > 127) bad("master_node_id must be 1..127");
  if (p_.drive_heartbeat_consumer_ms > 0 &&
      (p_.master_heartbeat_ms <= 0 || p_.drive_heartbeat_consumer_ms <= p_.master_heartbeat_ms)) {
    bad("drive_heartbeat_consumer_ms must exceed master_heartbeat_ms > 0");
  }
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    const CanopenJointParams& a = p_.joints[j];
    if (a.node_id < 1 || a.node_id > 127) bad(joint_name(j) + ": node_id must be 1..127");
    if (a.node_id == p_.master_node_id) bad(joint_name(j) + ": node_id equals master_node_id");
    for (std::size_t k = 0; k < j; ++k) {
      if (p_.joints[k].node_id == a.node_id) bad(joint_name(j) + ": node_id used twice");
    }
    if (!(std::abs(a.counts_per_rad) > 1e-6)) bad(joint_name(j) + ": counts_per_rad must not be 0");
    if (!(a.min_rad < a.max_rad)) bad(joint_name(j) + ": min_rad must be < max_rad");
    if (!(a.max_velocity_rad_s > 0) || !(a.max_acceleration_rad_s2 > 0)) bad(joint_name(j) + ": speed limits must be > 0");
    if (a.home_rad < a.min_rad || a.home_rad > a.max_rad) bad(joint_name(j) + ": home_rad outside the joint limits");
  }
}

// ------------------------------------------------------------ lifecycle ----

void CanopenMaster::start_stepped(hal::Time now) {
  if (started_) return;
  started_ = true;
  stepped_ = true;
  std::vector<CanFilter> filters;
  for (const Link& l : links_) {
    for (std::uint32_t base : {kCobEmcy, kCobTpdo1, kCobSdoTx, kCobHeartbeat}) {
      filters.push_back({base + l.node, kCanSffMask, false});
    }
  }
  t_->set_filters(filters);
  t_->set_error_reporting(true);
  for (Link& l : links_) enter(l, LinkState::kWaitBoot, now);
  next_cycle_ = now;
  last_sync_ = now;
}

void CanopenMaster::start() {
  if (run_.load()) return;
  start_stepped(hal::Clock::now());
  stepped_ = false;
  run_ = true;
  thread_ = std::thread([this] { thread_main(); });
}

void CanopenMaster::stop() {
  if (!run_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> l(out_m_);
  out_cv_.notify_all();
}

void CanopenMaster::thread_main() {
  pthread_setname_np(pthread_self(), "canopen-master");
  if (p_.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = p_.rt_priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) c_.rt_priority_failed = true;
  }
  next_cycle_ = hal::Clock::now() + period_;
  CanFrame f;
  while (run_.load(std::memory_order_relaxed)) {
    // Handle frames as they come until the deadline, then sleep the rest exactly.
    for (;;) {
      const hal::Time now = hal::Clock::now();
      if (now >= next_cycle_) break;
      const RxStatus r = t_->receive(f, next_cycle_ - now);
      if (r == RxStatus::kOk) {
        handle(f, hal::Clock::now());
        continue;
      }
      // Timeout (or a transport error, which the bus state reports): wait for the
      // deadline itself; receive() may wake up a little early.
      std::this_thread::sleep_until(next_cycle_);
      break;
    }
    const hal::Time now = hal::Clock::now();
    const auto late = now - next_cycle_;
    c_.last_lateness_ns = late.count();
    c_.max_lateness_ns = std::max<std::int64_t>(c_.max_lateness_ns, late.count());
    if (late > period_) {
      ++c_.cycle_overruns;
      next_cycle_ = now;  // skip missed cycles instead of bursting
    }
    cycle(now);
    if (hook_) hook_(now);
    next_cycle_ += period_;
  }
}

void CanopenMaster::step(hal::Time now) {
  if (!started_) start_stepped(now);
  CanFrame f;
  while (t_->receive(f, hal::Duration::zero()) == RxStatus::kOk) handle(f, now);
  if (now >= next_cycle_) {
    c_.last_lateness_ns = (now - next_cycle_).count();
    if (now - next_cycle_ > period_) {
      ++c_.cycle_overruns;
      next_cycle_ = now;
    }
    cycle(now);
    if (hook_) hook_(now);
    next_cycle_ += period_;
  }
}

// ------------------------------------------------------------- commands ----

void CanopenMaster::command(const hal::JointCommand& cmd) {
  const hal::Time now = hal::Clock::now();
  std::lock_guard<std::mutex> l(cmd_m_);
  cmd_ = cmd;
  ++cmd_seq_;
  cmd_time_ = stepped_ ? cmd.header.stamp : now;
}

hal::ReadStatus CanopenMaster::read(hal::JointStates& out, hal::Duration timeout) {
  std::unique_lock<std::mutex> l(out_m_);
  const std::uint64_t seen = seq_;
  if (!out_cv_.wait_for(l, timeout, [&] { return out_seq_ != seen || !run_.load(); })) {
    return hal::ReadStatus::kTimeout;
  }
  if (out_seq_ == seen) return hal::ReadStatus::kTimeout;  // stopped
  out = out_;
  seq_ = out_seq_;
  return health_.get().state == hal::HealthState::kFailed ? hal::ReadStatus::kError : hal::ReadStatus::kOk;
}

std::optional<hal::JointStates> CanopenMaster::latest() const {
  std::lock_guard<std::mutex> l(out_m_);
  if (out_seq_ == 0) return std::nullopt;
  return out_;
}

hal::DriverCounters CanopenMaster::counters() const {
  const CanopenCounters c = canopen_counters();
  hal::DriverCounters d;
  d.samples = c.states_published;
  d.errors = c.sdo_timeouts + c.sdo_aborts + c.emcy + c.heartbeat_losses + c.bus_off_events + c.tx_errors;
  d.reconnects = c.reinits;
  return d;
}

CanopenCounters CanopenMaster::canopen_counters() const {
  std::lock_guard<std::mutex> l(out_m_);
  return c_snap_;
}

DriveStatus CanopenMaster::drive_status(std::size_t joint) const {
  std::lock_guard<std::mutex> l(out_m_);
  return status_.at(joint);
}

bool CanopenMaster::all_running() const {
  std::lock_guard<std::mutex> l(out_m_);
  return std::all_of(status_.begin(), status_.end(), [](const DriveStatus& s) { return s.link == LinkState::kRunning; });
}

// --------------------------------------------------------------- frames ----

void CanopenMaster::send(const CanFrame& f) {
  if (t_->send(f) != TxStatus::kOk) ++c_.tx_errors;
}

void CanopenMaster::handle(const CanFrame& f, hal::Time now) {
  if (f.error) return;  // the transport tracks the bus state; cycle() reads it
  const CobInfo c = classify(f);
  Link* lp = nullptr;
  for (Link& l : links_) {
    if (l.node == c.node) lp = &l;
  }
  if (lp == nullptr) return;
  Link& l = *lp;
  switch (c.function) {
    case CobFunction::kHeartbeat: {
      const auto hb = parse_heartbeat(f);
      if (!hb) return;
      l.hb_seen = true;
      l.last_hb = now;
      l.nmt = hb->state;
      if (hb->state == NmtState::kBootUp) l.boot_seen = true;
      return;
    }
    case CobFunction::kTpdo: {
      // Our mapping (queue_configuration): statusword U16 + position actual I32. Decoded
      // in place (no allocation on the cycle thread); the generic unpack_pdo is the same.
      if (c.pdo != 1 || f.dlc < 6) return;
      l.sw = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
      l.sw_valid = true;
      l.pos = static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[2]) | (static_cast<std::uint32_t>(f.data[3]) << 8) |
                                        (static_cast<std::uint32_t>(f.data[4]) << 16) |
                                        (static_cast<std::uint32_t>(f.data[5]) << 24));
      l.pos_valid = true;
      l.last_tpdo = now;
      l.fresh = true;
      ++c_.tpdo_received;
      return;
    }
    case CobFunction::kSdoTx: {
      const auto m = parse_sdo(f);
      if (!m || !l.sdo_busy || l.sdo.empty()) return;
      const SdoJob& job = l.sdo.front();
      if (m->index != job.index || m->subindex != job.sub) return;  // stale answer
      l.sdo_busy = false;
      if (m->kind == SdoKind::kAbort) {
        ++c_.sdo_aborts;
        const std::string why = "SDO " + std::string(job.write ? "write " : "read ") + hex(job.index, 4) + ":" +
                                std::to_string(job.sub) + " aborted " + hex(m->value, 8) + " (" +
                                sdo_abort_text(m->value) + ")";
        l.reason = why;
        if (job.required) {
          l.sdo.clear();
          enter(l, LinkState::kFailed, now, why);
          return;
        }
      } else if (!job.write && job.expect_mask != 0 && (m->value & job.expect_mask) != job.expect) {
        const std::string why = "object " + hex(job.index, 4) + " = " + hex(m->value, 8) + ", expected " + hex(job.expect, 4);
        l.sdo.clear();
        enter(l, LinkState::kFailed, now, why);
        return;
      }
      l.sdo.pop_front();
      l.sdo_tries = 0;
      pump_sdo(l, now);  // next request at once: configuration takes ms, not cycles
      return;
    }
    case CobFunction::kEmcy: {
      const auto e = parse_emcy(f);
      if (!e) return;
      if (e->code != 0) {
        ++c_.emcy;
        l.last_emcy = e->code;
        l.reason = "EMCY " + hex(e->code, 4) + " (error register " + hex(e->error_register, 2) + ")";
      }
      return;
    }
    default: return;
  }
}

void CanopenMaster::pump_sdo(Link& l, hal::Time now) {
  if (l.sdo_busy || l.sdo.empty()) return;
  const SdoJob& j = l.sdo.front();
  send(j.write ? make_sdo_download(l.node, j.index, j.sub, j.value, j.size) : make_sdo_upload_request(l.node, j.index, j.sub));
  ++c_.sdo_requests;
  l.sdo_busy = true;
  l.sdo_sent = now;
}

// ---------------------------------------------------------------- links ----

void CanopenMaster::enter(Link& l, LinkState s, hal::Time now, std::string reason) {
  l.st = s;
  l.since = now;
  if (s != LinkState::kFailed) l.parked = false;
  l.phase = 0;
  l.phase_cycles = 0;
  if (!reason.empty()) l.reason = std::move(reason);
  switch (s) {
    case LinkState::kWaitBoot:
      l.sdo.clear();
      l.sdo_busy = false;
      l.boot_seen = false;
      l.hb_seen = false;
      l.sw_valid = false;
      send(make_nmt(NmtCommand::kResetNode, l.node));
      l.nmt_reset_sent = now;
      break;
    case LinkState::kConfigure:
      l.sdo.clear();
      l.sdo_busy = false;
      l.sdo_tries = 0;
      l.sw_valid = false;
      l.setpoint_pending = false;
      l.setpoint_valid = false;
      queue_configuration(l);
      pump_sdo(l, now);
      break;
    case LinkState::kRunning:
      l.ever_running = true;
      l.reason.clear();
      break;
    default: break;
  }
}

void CanopenMaster::queue_configuration(Link& l) {
  const CanopenJointParams& a = p_.joints[l.joint];
  const std::uint8_t n = l.node;
  auto w = [&](std::uint16_t i, std::uint8_t s, std::uint32_t v, std::uint8_t size) {
    l.sdo.push_back(SdoJob{true, i, s, v, size, true, 0, 0});
  };
  l.sdo.push_back(SdoJob{false, kObjDeviceType, 0, 0, 4, true, 0xFFFF, kDeviceTypeDrive});
  // TPDO1 = statusword + position actual, on every SYNC.
  w(kObjTpdoComm, 1, kCobIdDisabled | (kCobTpdo1 + n), 4);
  w(kObjTpdoMap, 0, 0, 1);
  w(kObjTpdoMap, 1, pdo_map_entry(kObjStatusword, 0, 16), 4);
  w(kObjTpdoMap, 2, pdo_map_entry(kObjPositionActual, 0, 32), 4);
  w(kObjTpdoMap, 0, 2, 1);
  w(kObjTpdoComm, 2, 1, 1);
  w(kObjTpdoComm, 1, kCobTpdo1 + n, 4);
  // RPDO1 = controlword + target position, applied on reception.
  w(kObjRpdoComm, 1, kCobIdDisabled | (kCobRpdo1 + n), 4);
  w(kObjRpdoMap, 0, 0, 1);
  w(kObjRpdoMap, 1, pdo_map_entry(kObjControlword, 0, 16), 4);
  w(kObjRpdoMap, 2, pdo_map_entry(kObjTargetPosition, 0, 32), 4);
  w(kObjRpdoMap, 0, 2, 1);
  w(kObjRpdoComm, 2, 255, 1);
  w(kObjRpdoComm, 1, kCobRpdo1 + n, 4);
  w(kObjHeartbeatProducer, 0, static_cast<std::uint32_t>(p_.heartbeat_producer_ms), 2);
  if (p_.drive_heartbeat_consumer_ms > 0 && p_.master_heartbeat_ms > 0) {
    // The drive's own watchdog on the master (CiA 301 heartbeat consumer).
    w(kObjHeartbeatConsumer, 1,
      (static_cast<std::uint32_t>(p_.master_node_id) << 16) | static_cast<std::uint32_t>(p_.drive_heartbeat_consumer_ms), 4);
  }
  // Software limits in counts (the sign of counts_per_rad may swap them).
  const std::int32_t c0 = a.to_counts(a.min_rad);
  const std::int32_t c1 = a.to_counts(a.max_rad);
  w(kObjSoftwareLimits, 1, static_cast<std::uint32_t>(std::min(c0, c1)), 4);
  w(kObjSoftwareLimits, 2, static_cast<std::uint32_t>(std::max(c0, c1)), 4);
  const double cpr = std::abs(a.counts_per_rad);
  l.profile_velocity = static_cast<std::uint32_t>(std::lround(a.max_velocity_rad_s * cpr));
  w(kObjProfileVelocity, 0, l.profile_velocity, 4);
  const auto acc = static_cast<std::uint32_t>(std::lround(a.max_acceleration_rad_s2 * cpr));
  w(kObjProfileAcceleration, 0, acc, 4);
  w(kObjProfileDeceleration, 0, acc, 4);
  if (l.need_home) {
    w(kObjHomingMethod, 0, static_cast<std::uint8_t>(p_.homing_method), 1);
    w(kObjHomeOffset, 0, static_cast<std::uint32_t>(l.home_offset), 4);
    w(kObjModesOfOperation, 0, static_cast<std::uint8_t>(kModeHoming), 1);
  } else {
    w(kObjModesOfOperation, 0, static_cast<std::uint8_t>(kModeProfilePosition), 1);
  }
}

void CanopenMaster::supervise(Link& l, hal::Time now) {
  const auto hb_timeout = std::chrono::milliseconds(p_.heartbeat_timeout_ms);
  // A boot-up from a drive we were using: it rebooted (power loss, watchdog).
  if (l.boot_seen && l.st != LinkState::kWaitBoot && l.st != LinkState::kConfigure) {
    l.boot_seen = false;
    ++c_.reinits;
    if (l.homed) {
      // Re-home at the last known position: the head was holding, so it has not moved.
      l.need_home = true;
      l.home_offset = l.pos;
    }
    l.fault_resets = 0;
    enter(l, LinkState::kConfigure, now, l.st == LinkState::kLost ? "" : "drive rebooted");
    return;
  }
  switch (l.st) {
    case LinkState::kWaitBoot:
      if (l.boot_seen) {
        l.boot_seen = false;
        enter(l, LinkState::kConfigure, now);
      } else if (now - l.nmt_reset_sent > std::chrono::milliseconds(p_.boot_timeout_ms)) {
        l.reason = "no boot-up from node " + std::to_string(l.node);
        send(make_nmt(NmtCommand::kResetNode, l.node));
        l.nmt_reset_sent = now;
      }
      return;
    case LinkState::kLost:
      if (l.hb_seen && now - l.last_hb < hb_timeout) {
        // Back without a reboot: position and homing are still valid.
        ++c_.reinits;
        l.need_home = !l.homed && p_.home_at_start;
        enter(l, LinkState::kConfigure, now, "");
      } else if (now - l.nmt_reset_sent > std::chrono::milliseconds(p_.boot_timeout_ms)) {
        // Maybe it rebooted with heartbeat off and we missed the boot-up: ask again.
        send(make_nmt(NmtCommand::kResetNode, l.node));
        l.nmt_reset_sent = now;
      }
      return;
    case LinkState::kFailed:
      if (!l.parked) return;
      break;  // a parked drive is still watched (heartbeat, TPDO1): it may be lost or reboot
    default: break;
  }
  // SDO supervision.
  if (l.sdo_busy && now - l.sdo_sent > std::chrono::milliseconds(p_.sdo_timeout_ms)) {
    ++c_.sdo_timeouts;
    l.sdo_busy = false;
    if (++l.sdo_tries > p_.sdo_retries) {
      const SdoJob& j = l.sdo.front();
      const std::string why = "SDO timeout on " + hex(j.index, 4) + ":" + std::to_string(j.sub);
      l.nmt_reset_sent = now;
      enter(l, LinkState::kLost, now, why);
      ++c_.heartbeat_losses;
      return;
    }
    pump_sdo(l, now);
  }
  // Heartbeat consumer: armed once the producer time is configured (after kConfigure).
  const bool armed = l.st != LinkState::kConfigure;
  if (armed && (!l.hb_seen || now - l.last_hb > hb_timeout) && now - l.since > hb_timeout) {
    ++c_.heartbeat_losses;
    l.nmt_reset_sent = now;
    l.sw_valid = false;
    enter(l, LinkState::kLost, now, "heartbeat lost (node " + std::to_string(l.node) + ")");
    return;
  }
  // TPDO1 supervision (heartbeat fine): heartbeats alone do not prove the process data flows.
  if (armed && now - l.since > hb_timeout && now - l.last_tpdo > hb_timeout) {
    ++c_.reinits;
    enter(l, LinkState::kConfigure, now, "no TPDO1 for " + std::to_string(p_.heartbeat_timeout_ms) + " ms");
  }
}

void CanopenMaster::run_link(Link& l, hal::Time now, bool follow, const hal::JointCommand& cmd) {
  const CanopenJointParams& a = p_.joints[l.joint];
  const State402 s = l.sw_valid ? decode_statusword(l.sw) : State402::kUnknown;
  const auto enable_timeout = std::chrono::milliseconds(p_.enable_timeout_ms);
  auto hold_here = [&] {
    if (l.pos_valid) l.target = l.pos;
  };
  switch (l.st) {
    case LinkState::kConfigure:
      if (l.sdo.empty() && !l.sdo_busy) {
        send(make_nmt(NmtCommand::kStart, l.node));
        enter(l, LinkState::kEnable, now);
        l.cw = kCwDisableVoltage;
      }
      return;
    case LinkState::kEnable:
      hold_here();
      if (!l.sw_valid) {
        l.cw = kCwDisableVoltage;
      } else if (s == State402::kFault || s == State402::kFaultReactionActive) {
        enter(l, LinkState::kFaultReset, now);
        return;
      } else if (s == State402::kOperationEnabled) {
        l.cw = kCwEnableOperation;
        if (l.need_home) {
          enter(l, LinkState::kHoming, now);
        } else {
          l.sdo.push_back(SdoJob{true, kObjModesOfOperation, 0, static_cast<std::uint8_t>(kModeProfilePosition), 1, true, 0, 0});
          pump_sdo(l, now);
          l.setpoint_valid = false;
          enter(l, LinkState::kRunning, now);
        }
        return;
      } else {
        l.cw = controlword_towards_enabled(s);
      }
      if (now - l.since > enable_timeout) {
        l.reason = std::string("enable timeout in state ") + to_string(s);
        enter(l, LinkState::kEnable, now);  // restart the walk (keeps reporting degraded)
      }
      return;
    case LinkState::kHoming:
      hold_here();
      if (!l.sdo.empty() || l.sdo_busy) return;
      if (s == State402::kFault) {
        enter(l, LinkState::kFaultReset, now);
        return;
      }
      if (l.phase == 0) {  // one cycle with bit 4 low so the start is a rising edge
        l.cw = kCwEnableOperation;
        l.phase = 1;
      } else if (l.phase == 1) {
        l.cw = kCwEnableOperation | kCwNewSetPoint;
        // sw bit 12 (homing attained) + bit 10, seen at least 2 cycles after the start.
        if (++l.phase_cycles >= 3 && (l.sw & kSwSetPointAck) && (l.sw & kSwTargetReached)) {
          l.cw = kCwEnableOperation;
          l.homed = true;
          l.need_home = false;
          l.sdo.push_back(SdoJob{true, kObjModesOfOperation, 0, static_cast<std::uint8_t>(kModeProfilePosition), 1, true, 0, 0});
          pump_sdo(l, now);
          l.phase = 2;
        } else if (l.sw & kSwFollowingError) {
          enter(l, LinkState::kFailed, now, "homing error");
          return;
        }
      } else if (l.phase == 2) {
        l.setpoint_valid = false;
        enter(l, LinkState::kRunning, now);
        return;
      }
      if (now - l.since > enable_timeout) enter(l, LinkState::kFailed, now, "homing timeout");
      return;
    case LinkState::kFaultReset: {
      hold_here();
      if (l.phase == 0) {
        if (l.fault_resets == 0 || now - l.fault_window_start > std::chrono::duration<double>(p_.fault_reset_window_s)) {
          l.fault_window_start = now;
          l.fault_resets = 0;
          l.retry_delay_s = 0;
        }
        if (l.fault_resets >= p_.max_fault_resets) {
          park(l, now);
          return;
        }
        ++l.fault_resets;
        ++c_.fault_resets;
        l.cw = kCwDisableVoltage;  // bit 7 low ...
        l.phase = 1;
      } else if (l.phase == 1) {
        l.cw = kCwFaultReset;  // ... then the rising edge
        l.phase = 2;
        l.phase_cycles = 0;
      } else {
        l.cw = kCwDisableVoltage;
        if (s != State402::kFault && s != State402::kFaultReactionActive && s != State402::kUnknown) {
          enter(l, LinkState::kEnable, now);
        } else if (++l.phase_cycles > 10) {
          l.phase = 0;  // try again (counted against max_fault_resets)
        }
      }
      return;
    }
    case LinkState::kFailed: {
      // Parked in fault: disabled; one fault reset per retry interval while the fault
      // persists (the interval doubles up to fault_retry_max_s).
      if (!l.parked) return;
      hold_here();
      if (l.phase == 0) {
        l.cw = kCwDisableVoltage;
        if (l.retry_at != hal::Time::max() && now >= l.retry_at) {
          ++c_.fault_resets;
          l.phase = 1;
        }
      } else if (l.phase == 1) {
        l.cw = kCwFaultReset;  // rising edge of bit 7
        l.phase = 2;
        l.phase_cycles = 0;
      } else {
        l.cw = kCwDisableVoltage;
        if (s != State402::kFault && s != State402::kFaultReactionActive && s != State402::kUnknown) {
          enter(l, LinkState::kEnable, now);  // the reset took: the fault is gone
        } else if (++l.phase_cycles > 10) {
          l.phase = 0;
          schedule_retry(l, now);
        }
      }
      return;
    }
    case LinkState::kRunning: {
      if (s == State402::kFault || s == State402::kFaultReactionActive) {
        enter(l, LinkState::kFaultReset, now, l.reason.empty() ? "drive fault" : l.reason);
        return;
      }
      if (l.sw_valid && s != State402::kOperationEnabled) {
        enter(l, LinkState::kEnable, now, std::string("drive left operation enabled: ") + to_string(s));
        return;
      }
      // Desired target in counts.
      std::int32_t want = l.pos;
      if (follow) {
        double rad = cmd.target_rad[l.joint];
        if (!std::isfinite(rad)) {
          rad = l.setpoint_valid ? a.to_rad(l.setpoint) : a.to_rad(l.pos);
        } else if (rad < a.min_rad || rad > a.max_rad) {
          rad = std::clamp(rad, a.min_rad, a.max_rad);
        }
        want = a.to_counts(rad);
        // Speed: the commanded one, never above the limit.
        double v = cmd.max_velocity_rad_s[l.joint];
        v = (v > 0 && std::isfinite(v)) ? std::min(v, a.max_velocity_rad_s) : a.max_velocity_rad_s;
        const auto pv = static_cast<std::uint32_t>(std::max(1L, std::lround(v * std::abs(a.counts_per_rad))));
        if (std::abs(static_cast<double>(pv) - l.profile_velocity) > kVelocityRewriteRatio * l.profile_velocity &&
            l.sdo.empty()) {
          l.profile_velocity = pv;
          l.sdo.push_back(SdoJob{true, kObjProfileVelocity, 0, pv, 4, false, 0, 0});
          pump_sdo(l, now);
        }
      } else {
        // HOLD: halt (bit 8) decelerates with 0x6084 and stays; no set-point is given,
        // so the drive never turns back to where the hold began.
        l.cw = kCwEnableOperation | kCwChangeImmediately | kCwHalt;
        if (l.pos_valid) l.target = l.pos;
        l.setpoint_valid = false;
        l.setpoint_pending = false;
        return;
      }
      const auto deadband = static_cast<std::int32_t>(std::abs(p_.target_deadband_rad * a.counts_per_rad));
      if (l.setpoint_pending) {
        if ((l.sw & kSwSetPointAck) != 0 || ++l.setpoint_wait > kSetpointAckCycles) {
          l.cw = kCwEnableOperation | kCwChangeImmediately;  // bit 4 low: handshake done
          l.setpoint_pending = false;
        }
      } else if ((l.sw & kSwSetPointAck) == 0 &&
                 (!l.setpoint_valid || std::abs(static_cast<std::int64_t>(want) - l.setpoint) > deadband)) {
        l.target = want;
        l.setpoint = want;
        l.setpoint_valid = true;
        l.setpoint_pending = true;
        l.setpoint_wait = 0;
        l.cw = kCwEnableOperation | kCwChangeImmediately | kCwNewSetPoint;
      } else {
        l.cw = kCwEnableOperation | kCwChangeImmediately;
      }
      return;
    }
    default: return;
  }
}

void CanopenMaster::schedule_retry(Link& l, hal::Time now) {
  if (p_.fault_retry_s <= 0) {
    l.retry_at = hal::Time::max();
    return;
  }
  l.retry_delay_s = l.retry_delay_s <= 0 ? p_.fault_retry_s
                                         : std::min(2 * l.retry_delay_s, std::max(p_.fault_retry_s, p_.fault_retry_max_s));
  l.retry_at = now + std::chrono::duration_cast<hal::Duration>(std::chrono::duration<double>(l.retry_delay_s));
}

void CanopenMaster::park(Link& l, hal::Time now) {
  l.cw = kCwDisableVoltage;
  const std::string what =
      "fault persists after " + std::to_string(l.fault_resets) + " resets (last EMCY " + hex(l.last_emcy, 4) + "); ";
  enter(l, LinkState::kFailed, now,
        what + (p_.fault_retry_s > 0 ? "disabled, reset retried every " + fmt_seconds(std::max(p_.fault_retry_s, p_.fault_retry_max_s)) + " s at most"
                                     : "disabled until re-armed"));
  l.parked = true;
  schedule_retry(l, now);
}

int CanopenMaster::rearm() {
  rearm_.store(true);
  return failed_links_.load();
}

void CanopenMaster::apply_rearm(hal::Time now) {
  for (Link& l : links_) {
    if (l.st != LinkState::kFailed) continue;
    l.fault_resets = 0;
    l.fault_window_start = now;
    l.retry_delay_s = 0;
    if (l.parked) {
      l.retry_at = now;  // reset at once (unless one is under way)
      continue;
    }
    if (l.homed) {  // NMT reset: re-home at the last known position, as after a reboot
      l.need_home = true;
      l.home_offset = l.pos;
    }
    ++c_.reinits;
    enter(l, LinkState::kWaitBoot, now, "re-armed");
  }
}

// ---------------------------------------------------------------- cycle ----

void CanopenMaster::cycle(hal::Time now) {
  ++c_.cycles;
  // 1. Publish what the previous SYNC latched.
  publish(last_sync_);

  // 2. Bus state.
  const BusState bs = t_->bus_state();
  if (bs == BusState::kBusOff && !bus_off_) {
    bus_off_ = true;
    ++c_.bus_off_events;
  } else if (bs != BusState::kBusOff && bus_off_) {
    bus_off_ = false;  // lost drives come back through their heartbeat / boot-up
  }

  // 3. Command snapshot.
  // try_lock: if a (possibly preempted) caller holds the box, use the previous snapshot
  // rather than wait: no priority inversion on the cycle path.
  if (cmd_m_.try_lock()) {
    cmd_snap_ = cmd_;
    cmd_seq_snap_ = cmd_seq_;
    cmd_time_snap_ = cmd_time_;
    cmd_m_.unlock();
  }
  const hal::JointCommand& cmd = cmd_snap_;
  const std::uint64_t cmd_seq = cmd_seq_snap_;
  const hal::Time cmd_time = cmd_time_snap_;
  bool cmd_ok = cmd_seq > 0 && !cmd.hold;
  for (double t : cmd.target_rad) {
    if (!std::isfinite(t)) cmd_ok = false;
  }
  if (cmd_seq > 0 && !cmd.hold && !cmd_ok) ++c_.bad_commands;
  if (p_.command_timeout_s > 0 && now - cmd_time > std::chrono::duration<double>(p_.command_timeout_s)) cmd_ok = false;

  if (bus_off_) {
    // Nothing can be sent. Keep supervising: the drives' heartbeats are gone too.
    for (Link& l : links_) {
      if (l.st != LinkState::kLost && l.st != LinkState::kFailed && l.st != LinkState::kWaitBoot &&
          now - l.last_hb > std::chrono::milliseconds(p_.heartbeat_timeout_ms)) {
        ++c_.heartbeat_losses;
        enter(l, LinkState::kLost, now, "CAN bus-off");
      }
    }
    hold_ = true;
    update_health(now);
    return;
  }

  if (rearm_.exchange(false)) apply_rearm(now);
  for (Link& l : links_) supervise(l, now);
  const bool all_running =
      std::all_of(links_.begin(), links_.end(), [](const Link& l) { return l.st == LinkState::kRunning; });
  if (!all_running) {
    hold_ = true;
  } else if (hold_ && cmd_seq > hold_end_cmd_seq_) {
    hold_ = false;  // released by a command newer than the hold
  }
  if (hold_) hold_end_cmd_seq_ = cmd_seq;  // commands given during a hold are stale
  const bool follow = !hold_ && cmd_ok;
  for (Link& l : links_) run_link(l, now, follow, cmd);
  if (follow) {
    for (std::size_t j = 0; j < hal::kJointCount; ++j) {
      const double t = cmd.target_rad[j];
      if (t < p_.joints[j].min_rad || t > p_.joints[j].max_rad) ++c_.targets_clamped;
    }
  }

  // 4. RPDO1 to every drive that is operational, then SYNC.
  for (Link& l : links_) {
    if (l.st == LinkState::kEnable || l.st == LinkState::kHoming || l.st == LinkState::kRunning ||
        l.st == LinkState::kFaultReset || (l.st == LinkState::kFailed && l.parked)) {
      // RPDO1 = controlword U16 + target position I32, encoded in place (no allocation).
      CanFrame f;
      f.id = kCobRpdo1 + l.node;
      f.dlc = 6;
      const auto t = static_cast<std::uint32_t>(l.target);
      f.data = {static_cast<std::uint8_t>(l.cw), static_cast<std::uint8_t>(l.cw >> 8), static_cast<std::uint8_t>(t),
                static_cast<std::uint8_t>(t >> 8), static_cast<std::uint8_t>(t >> 16), static_cast<std::uint8_t>(t >> 24),
                0, 0};
      send(f);
      ++c_.rpdo_sent;
    }
  }
  if (p_.master_heartbeat_ms > 0 &&
      (last_master_hb_ == hal::Time{} || now - last_master_hb_ >= std::chrono::milliseconds(p_.master_heartbeat_ms))) {
    send(make_heartbeat(static_cast<std::uint8_t>(p_.master_node_id), NmtState::kOperational));
    last_master_hb_ = now;
  }
  send(make_sync());
  ++c_.sync_sent;
  last_sync_ = now;
  update_health(now);
}

void CanopenMaster::publish(hal::Time stamp) {
  hal::JointStates s;
  s.header.stamp = stamp;
  s.header.frame_id = "head_joints";
  const double dt = hal::to_seconds(period_);
  for (Link& l : links_) {
    const CanopenJointParams& a = p_.joints[l.joint];
    const bool ok = l.pos_valid && l.fresh &&
                    (l.st == LinkState::kRunning || l.st == LinkState::kEnable || l.st == LinkState::kHoming ||
                     l.st == LinkState::kFaultReset) &&
                    (l.homed || !p_.home_at_start);
    s.position_rad[l.joint] = l.pos_valid ? a.to_rad(l.pos) : 0.0;
    s.velocity_rad_s[l.joint] = (ok && l.prev_valid)
                                  // in 64 bits: a drive (or a frame on the bus) can report any int32,
                                  // and the step from INT32_MIN to a positive count overflows 32
                                  ? static_cast<double>(std::int64_t{l.pos} - std::int64_t{l.prev_pos}) / a.counts_per_rad / dt
                                  : 0.0;
    s.valid[l.joint] = ok;
    l.prev_valid = ok;
    l.prev_pos = l.pos;
    l.fresh = false;
  }
  std::lock_guard<std::mutex> lk(out_m_);
  s.header.seq = out_seq_ + 1;
  out_ = s;
  ++out_seq_;
  ++c_.states_published;
  c_snap_ = c_;
  for (const Link& l : links_) {
    DriveStatus& d = status_[l.joint];
    d.link = l.st;
    d.nmt = l.nmt;
    d.state = l.sw_valid ? decode_statusword(l.sw) : State402::kUnknown;
    d.statusword = l.sw;
    d.position_counts = l.pos;
    d.position_valid = l.pos_valid;
    d.homed = l.homed;
    d.last_emcy_code = l.last_emcy;
    d.reason = l.reason;
  }
  out_cv_.notify_all();
}

void CanopenMaster::update_health(hal::Time now) {
  // Signature of everything health depends on; rebuild the text only on change.
  std::uint32_t sig = bus_off_ ? 1u : 0u;
  bool failed = bus_off_;
  bool degraded = false;
  int n_failed = 0;
  for (const Link& l : links_) {
    if (l.st == LinkState::kFailed) ++n_failed;
    const bool long_lost = l.st == LinkState::kLost && now - l.since > std::chrono::duration<double>(p_.lost_failed_after_s);
    sig = sig * 31u + static_cast<std::uint32_t>(l.st) * 2u + (long_lost ? 1u : 0u);
    sig = sig * 31u + static_cast<std::uint32_t>(std::hash<std::string>{}(l.reason));  // no allocation
    if (l.st == LinkState::kFailed || long_lost) failed = true;
    if (l.st != LinkState::kRunning) degraded = true;
  }
  failed_links_.store(n_failed, std::memory_order_relaxed);
  if (sig == health_sig_) return;
  health_sig_ = sig;
  if (!failed && !degraded) {
    health_.set(hal::HealthState::kOk);
    return;
  }
  std::string why;
  if (bus_off_) why = "CAN bus-off";
  for (const Link& l : links_) {
    if (l.st == LinkState::kRunning) continue;
    if (!why.empty()) why += "; ";
    why += joint_name(l.joint) + " (node " + std::to_string(l.node) + "): " + to_string(l.st);
    if (!l.reason.empty()) why += ": " + l.reason;
  }
  health_.set(failed ? hal::HealthState::kFailed : hal::HealthState::kDegraded, why);
}

}  // namespace att::drivers::canopen
