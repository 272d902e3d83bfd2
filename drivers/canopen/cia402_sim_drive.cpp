#include "drivers/canopen/cia402_sim_drive.hpp"

#include <pthread.h>

#include <algorithm>
#include <cmath>

namespace att::drivers::canopen {

namespace {
constexpr double kTargetWindowCounts = 1.0;
constexpr double kMaxSubstepS = 0.001;
constexpr std::uint8_t kErrorRegisterGeneric = 0x01;
bool sync_type(std::uint32_t t) { return t >= 1 && t <= 240; }
std::int32_t as_i32(std::uint32_t v) { return static_cast<std::int32_t>(v); }
}  // namespace

Cia402SimDrive::Cia402SimDrive(std::shared_ptr<CanTransport> endpoint, SimDriveParams params)
    : ep_(std::move(endpoint)), p_(params) {
  std::lock_guard<std::mutex> l(m_);
  phys_counts_ = p_.initial_position_counts;
  encoder_offset_ = 0;
  reset_communication_locked();
  reset_application_locked();
}

Cia402SimDrive::~Cia402SimDrive() { stop(); }

void Cia402SimDrive::reset_communication_locked() {
  const std::uint8_t n = p_.node_id;
  auto put = [&](std::uint16_t i, std::uint8_t s, std::uint32_t v, std::uint8_t size, bool w) {
    od_[key(i, s)] = Obj{v, size, w, false};
  };
  put(kObjDeviceType, 0, 0x00020000u | kDeviceTypeDrive, 4, false);
  put(kObjErrorRegister, 0, 0, 1, false);
  put(kObjHeartbeatProducer, 0, p_.default_heartbeat_ms, 2, true);
  put(kObjHeartbeatConsumer, 0, 1, 1, false);
  put(kObjHeartbeatConsumer, 1, 0, 4, true);
  consumer_armed_ = false;
  put(0x1018, 0, 1, 1, false);
  put(0x1018, 1, 0x00000ADDu, 4, false);  // vendor id of the simulator
  for (int k = 0; k < 2; ++k) {
    const auto rc = static_cast<std::uint16_t>(kObjRpdoComm + k);
    const auto rm = static_cast<std::uint16_t>(kObjRpdoMap + k);
    const auto tc = static_cast<std::uint16_t>(kObjTpdoComm + k);
    const auto tm = static_cast<std::uint16_t>(kObjTpdoMap + k);
    put(rc, 0, 2, 1, false);
    put(rc, 1, (k == 0 ? 0u : kCobIdDisabled) | ((k == 0 ? kCobRpdo1 : kCobRpdo2) + n), 4, true);
    put(rc, 2, 255, 1, true);
    put(tc, 0, 5, 1, false);
    put(tc, 1, (k == 0 ? 0u : kCobIdDisabled) | ((k == 0 ? kCobTpdo1 : kCobTpdo2) + n), 4, true);
    put(tc, 2, 255, 1, true);
    put(tc, 3, 0, 2, true);
    put(tc, 5, 0, 2, true);
    put(rm, 0, k == 0 ? 1 : 0, 1, true);
    put(tm, 0, k == 0 ? 1 : 0, 1, true);
    for (std::uint8_t s = 1; s <= 8; ++s) {
      put(rm, s, 0, 4, true);
      put(tm, s, 0, 4, true);
    }
  }
  od_[key(kObjRpdoMap, 1)].value = pdo_map_entry(kObjControlword, 0, 16);
  od_[key(kObjTpdoMap, 1)].value = pdo_map_entry(kObjStatusword, 0, 16);
  sync_count_ = {};
  rpdo_pending_ = {};
  tpdo_last_ = {};
  last_heartbeat_.reset();
}

void Cia402SimDrive::reset_application_locked() {
  auto put = [&](std::uint16_t i, std::uint8_t s, std::uint32_t v, std::uint8_t size, bool w, bool map) {
    od_[key(i, s)] = Obj{v, size, w, map};
  };
  put(kObjErrorCode, 0, 0, 2, false, false);
  put(kObjControlword, 0, 0, 2, true, true);
  put(kObjStatusword, 0, 0, 2, false, true);
  put(kObjModesOfOperation, 0, 0, 1, true, true);
  put(kObjModesDisplay, 0, 0, 1, false, true);
  put(kObjPositionActual, 0, 0, 4, false, true);
  put(kObjVelocityActual, 0, 0, 4, false, true);
  put(kObjTargetPosition, 0, 0, 4, true, true);
  put(kObjHomeOffset, 0, 0, 4, true, false);
  put(kObjSoftwareLimits, 0, 2, 1, false, false);
  put(kObjSoftwareLimits, 1, 0, 4, true, false);
  put(kObjSoftwareLimits, 2, 0, 4, true, false);
  put(kObjProfileVelocity, 0, p_.default_profile_velocity, 4, true, true);
  put(kObjProfileAcceleration, 0, p_.default_profile_acceleration, 4, true, false);
  put(kObjProfileDeceleration, 0, p_.default_profile_acceleration, 4, true, false);
  put(kObjHomingMethod, 0, static_cast<std::uint8_t>(kHomingCurrentPosition), 1, true, false);
  put(kObjHomingSpeeds, 0, 2, 1, false, false);
  put(kObjHomingSpeeds, 1, 1000, 4, true, false);
  put(kObjHomingSpeeds, 2, 100, 4, true, false);
  put(kObjHomingAcceleration, 0, 10000, 4, true, false);
  put(kObjSupportedModes, 0, (1u << 0) | (1u << 5), 4, false, false);  // pp + homing
  state_ = State402::kSwitchOnDisabled;  // transition 1 happens at once after init
  cw_prev_ = 0;
  sw_extra_ = 0;
  homed_ = false;
  vel_ = 0;
  moving_ = false;
  pending_target_.reset();
  target_ = reported_locked();
  od_[key(kObjErrorRegister, 0)].value = 0;
}

std::int32_t Cia402SimDrive::reported_locked() const {
  return static_cast<std::int32_t>(std::lround(phys_counts_ - encoder_offset_));
}
std::int32_t Cia402SimDrive::limit_min_locked() const { return as_i32(od_.at(key(kObjSoftwareLimits, 1)).value); }
std::int32_t Cia402SimDrive::limit_max_locked() const { return as_i32(od_.at(key(kObjSoftwareLimits, 2)).value); }

void Cia402SimDrive::send_locked(const CanFrame& f) {
  if (silent_ || !powered_) return;
  ep_->send(f);
}

void Cia402SimDrive::boot_locked(hal::Time now) {
  powered_ = true;
  nmt_ = NmtState::kPreOperational;
  send_locked(make_heartbeat(p_.node_id, NmtState::kBootUp));
  last_heartbeat_ = now;
}

void Cia402SimDrive::power_on(hal::Time now) {
  std::lock_guard<std::mutex> l(m_);
  if (powered_) return;
  boot_locked(now);
  last_advance_ = now;
}

void Cia402SimDrive::power_cycle(hal::Time now) {
  std::lock_guard<std::mutex> l(m_);
  powered_ = false;
  encoder_offset_ = phys_counts_;  // incremental encoder restarts at 0
  reset_communication_locked();
  reset_application_locked();
  boot_locked(now);
  last_advance_ = now;
}

void Cia402SimDrive::step(hal::Time now) {
  {
    std::lock_guard<std::mutex> l(m_);
    if (!powered_) {
      boot_locked(now);
      last_advance_ = now;
    }
  }
  CanFrame f;
  while (ep_->receive(f, hal::Duration::zero()) == RxStatus::kOk) {
    std::lock_guard<std::mutex> l(m_);
    advance_locked(now);
    handle_locked(f, now);
  }
  std::lock_guard<std::mutex> l(m_);
  advance_locked(now);
}

void Cia402SimDrive::start(hal::Duration period, int rt_priority) {
  if (run_.exchange(true)) return;
  thread_ = std::thread([this, period, rt_priority] {
    pthread_setname_np(pthread_self(), "cia402-sim");
    if (rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = rt_priority;
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    }
    power_on(hal::Clock::now());
    hal::Time next = hal::Clock::now();
    CanFrame f;
    while (run_.load()) {
      next += period;
      // Handle frames as they arrive (a SYNC is answered within microseconds), then
      // advance motion at the step deadline.
      for (;;) {
        const hal::Time now = hal::Clock::now();
        if (now >= next) break;
        if (ep_->receive(f, next - now) != RxStatus::kOk) continue;
        const hal::Time t = hal::Clock::now();
        std::lock_guard<std::mutex> l(m_);
        advance_locked(t);
        handle_locked(f, t);
      }
      const hal::Time now = hal::Clock::now();
      if (now - next > std::chrono::milliseconds(50)) next = now;  // we were suspended
      std::lock_guard<std::mutex> l(m_);
      advance_locked(now);
    }
  });
}

void Cia402SimDrive::stop() {
  if (!run_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

// -------------------------------------------------------------- frames ----

void Cia402SimDrive::handle_locked(const CanFrame& f, hal::Time now) {
  if (silent_ || !powered_ || f.error) return;
  const CobInfo c = classify(f);
  switch (c.function) {
    case CobFunction::kNmt: {
      const auto m = parse_nmt(f);
      if (!m || (m->node != 0 && m->node != p_.node_id)) return;
      switch (m->command) {
        case NmtCommand::kStart: nmt_ = NmtState::kOperational; break;
        case NmtCommand::kStop: nmt_ = NmtState::kStopped; break;
        case NmtCommand::kEnterPreOperational: nmt_ = NmtState::kPreOperational; break;
        case NmtCommand::kResetNode:
          reset_communication_locked();
          reset_application_locked();
          boot_locked(now);
          break;
        case NmtCommand::kResetCommunication:
          reset_communication_locked();
          boot_locked(now);
          break;
      }
      return;
    }
    case CobFunction::kSync:
      if (nmt_ == NmtState::kOperational) handle_sync_locked(now);
      return;
    case CobFunction::kHeartbeat: {
      const std::uint32_t consumer = od_[key(kObjHeartbeatConsumer, 1)].value;
      if ((consumer & 0xFFFF) != 0 && c.node == ((consumer >> 16) & 0x7F)) {
        consumer_armed_ = true;  // CiA 301: monitoring starts with the first heartbeat
        last_consumer_hb_ = now;
      }
      return;
    }
    case CobFunction::kSdoRx: {
      if (c.node != p_.node_id || nmt_ == NmtState::kStopped) return;
      const auto m = parse_sdo(f);
      ++sdo_requests_;
      if (!m) {
        if (f.dlc == 8) {
          send_locked(make_sdo_abort(p_.node_id, static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8)), f.data[3],
                                     kSdoAbortCommand, false));
        }
        return;
      }
      handle_sdo_locked(*m);
      return;
    }
    case CobFunction::kRpdo:
      if (nmt_ != NmtState::kOperational) return;
      for (int n = 0; n < 2; ++n) {
        const std::uint32_t cob = od_[key(static_cast<std::uint16_t>(kObjRpdoComm + n), 1)].value;
        if ((cob & kCobIdDisabled) == 0 && (cob & kCanSffMask) == f.id) handle_rpdo_locked(n, f);
      }
      return;
    default: return;
  }
}

void Cia402SimDrive::handle_sdo_locked(const SdoMessage& m) {
  const std::uint8_t n = p_.node_id;
  switch (m.kind) {
    case SdoKind::kDownloadRequest: {
      const std::uint32_t abort = write_locked(m.index, m.subindex, m.value, m.size, false);
      send_locked(abort == 0 ? make_sdo_download_response(n, m.index, m.subindex)
                             : make_sdo_abort(n, m.index, m.subindex, abort, false));
      return;
    }
    case SdoKind::kUploadRequest: {
      std::uint32_t v = 0;
      std::uint8_t size = 4;
      const std::uint32_t abort = read_locked(m.index, m.subindex, v, size);
      send_locked(abort == 0 ? make_sdo_upload_response(n, m.index, m.subindex, v, size)
                             : make_sdo_abort(n, m.index, m.subindex, abort, false));
      return;
    }
    default: return;  // a client abort: nothing in progress for expedited transfers
  }
}

void Cia402SimDrive::handle_sync_locked(hal::Time now) {
  (void)now;
  for (int n = 0; n < 2; ++n) {
    if (rpdo_pending_[n]) {
      const CanFrame f = *rpdo_pending_[n];
      rpdo_pending_[n].reset();
      const auto map = mapping_locked(static_cast<std::uint16_t>(kObjRpdoMap + n));
      if (const auto vals = unpack_pdo(f, map)) apply_rpdo_locked(map, *vals);
    }
  }
  for (int n = 0; n < 2; ++n) {
    const auto comm = static_cast<std::uint16_t>(kObjTpdoComm + n);
    const std::uint32_t cob = od_[key(comm, 1)].value;
    const std::uint32_t type = od_[key(comm, 2)].value;
    if ((cob & kCobIdDisabled) != 0 || !sync_type(type)) continue;
    if (++sync_count_[n] >= static_cast<int>(type)) {
      sync_count_[n] = 0;
      send_tpdo_locked(n);
    }
  }
}

void Cia402SimDrive::handle_rpdo_locked(int n, const CanFrame& f) {
  const std::uint32_t type = od_[key(static_cast<std::uint16_t>(kObjRpdoComm + n), 2)].value;
  if (type <= 240) {
    rpdo_pending_[n] = f;  // synchronous: applied at the next SYNC
    return;
  }
  const auto map = mapping_locked(static_cast<std::uint16_t>(kObjRpdoMap + n));
  const auto vals = unpack_pdo(f, map);
  if (!vals) return;  // too short: CiA 301 would send EMCY 0x8210; ignored here
  apply_rpdo_locked(map, *vals);
}

void Cia402SimDrive::apply_rpdo_locked(const std::vector<PdoMapEntry>& map, const std::vector<std::uint32_t>& vals) {
  // A PDO is one consistent set: the controlword (whose bit 4 edge starts a move) acts
  // after the other mapped objects (the target) have been written.
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map[i].index != kObjControlword) write_locked(map[i].index, map[i].sub, vals[i], 0, true);
  }
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map[i].index == kObjControlword) write_locked(map[i].index, map[i].sub, vals[i], 0, true);
  }
}

std::vector<PdoMapEntry> Cia402SimDrive::mapping_locked(std::uint16_t map_index) const {
  std::vector<PdoMapEntry> out;
  const std::uint32_t count = od_.at(key(map_index, 0)).value;
  for (std::uint32_t s = 1; s <= count && s <= 8; ++s) {
    out.push_back(decode_pdo_map_entry(od_.at(key(map_index, static_cast<std::uint8_t>(s))).value));
  }
  return out;
}

void Cia402SimDrive::send_tpdo_locked(int n) {
  refresh_locked();
  const auto comm = static_cast<std::uint16_t>(kObjTpdoComm + n);
  const auto map = mapping_locked(static_cast<std::uint16_t>(kObjTpdoMap + n));
  std::vector<std::uint32_t> vals;
  for (const PdoMapEntry& e : map) {
    const auto it = od_.find(key(e.index, e.sub));
    vals.push_back(it == od_.end() ? 0 : it->second.value);
  }
  if (const auto f = pack_pdo(od_[key(comm, 1)].value, map, vals)) {
    send_locked(*f);
    tpdo_last_[n] = *f;
  }
}

// ------------------------------------------------------- object dictionary ----

void Cia402SimDrive::refresh_locked() {
  od_[key(kObjStatusword, 0)].value = statusword_bits(state_) | kSwRemote | sw_extra_;
  od_[key(kObjPositionActual, 0)].value = static_cast<std::uint32_t>(reported_locked());
  od_[key(kObjVelocityActual, 0)].value = static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(vel_)));
  od_[key(kObjModesDisplay, 0)].value = od_[key(kObjModesOfOperation, 0)].value;
}

std::uint32_t Cia402SimDrive::read_locked(std::uint16_t index, std::uint8_t sub, std::uint32_t& value,
                                          std::uint8_t& size) {
  refresh_locked();
  const auto it = od_.find(key(index, sub));
  if (it == od_.end()) {
    return od_.lower_bound(key(index, 0)) != od_.end() && (od_.lower_bound(key(index, 0))->first >> 8) == index
               ? kSdoAbortNoSubindex
               : kSdoAbortNoObject;
  }
  value = it->second.value;
  size = it->second.size;
  return 0;
}

std::uint32_t Cia402SimDrive::write_locked(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                           std::uint8_t size, bool from_pdo) {
  const auto it = od_.find(key(index, sub));
  if (it == od_.end()) {
    const auto lb = od_.lower_bound(key(index, 0));
    return lb != od_.end() && (lb->first >> 8) == index ? kSdoAbortNoSubindex : kSdoAbortNoObject;
  }
  Obj& o = it->second;
  if (!o.writable) return kSdoAbortReadOnly;
  if (size != 0 && size != o.size) return kSdoAbortLength;
  if (o.size < 4) value &= (1u << (8 * o.size)) - 1u;

  const bool is_rpdo_comm = index == kObjRpdoComm || index == kObjRpdoComm + 1;
  const bool is_tpdo_comm = index == kObjTpdoComm || index == kObjTpdoComm + 1;
  const bool is_rpdo_map = index == kObjRpdoMap || index == kObjRpdoMap + 1;
  const bool is_tpdo_map = index == kObjTpdoMap || index == kObjTpdoMap + 1;
  if (is_rpdo_map || is_tpdo_map) {
    const auto comm = static_cast<std::uint16_t>(index - 0x200);  // 0x1600 -> 0x1400, 0x1A00 -> 0x1800
    const bool enabled = (od_[key(comm, 1)].value & kCobIdDisabled) == 0;
    if (sub == 0) {
      if (value > 8) return kSdoAbortValueRange;
      if (enabled) return kSdoAbortDeviceState;
      std::uint32_t bits = 0;
      for (std::uint32_t s = 1; s <= value; ++s) {
        const PdoMapEntry e = decode_pdo_map_entry(od_[key(index, static_cast<std::uint8_t>(s))].value);
        const auto m = od_.find(key(e.index, e.sub));
        if (m == od_.end() || !m->second.mappable || e.bits != 8 * m->second.size) return kSdoAbortNoMapping;
        bits += e.bits;
      }
      if (bits > 64) return 0x06040042;  // number and length of objects exceed PDO length
    } else {
      if (od_[key(index, 0)].value != 0) return kSdoAbortDeviceState;
      const PdoMapEntry e = decode_pdo_map_entry(value);
      const auto m = od_.find(key(e.index, e.sub));
      if (m == od_.end() || !m->second.mappable || e.bits != 8 * m->second.size) return kSdoAbortNoMapping;
    }
    o.value = value;
    return 0;
  }
  if ((is_rpdo_comm || is_tpdo_comm) && sub == 2) {
    if (value > 240 && value < 254) return kSdoAbortValueRange;
  }
  if ((is_rpdo_comm || is_tpdo_comm) && sub == 1) {
    const bool was_enabled = (o.value & kCobIdDisabled) == 0;
    const bool now_enabled = (value & kCobIdDisabled) == 0;
    // CiA 301: the COB-ID may only change while the PDO is disabled.
    if (was_enabled && now_enabled && (value & kCanSffMask) != (o.value & kCanSffMask)) return kSdoAbortValueRange;
    const int n = index & 1;
    if (is_tpdo_comm) sync_count_[n] = 0;
    if (is_rpdo_comm) rpdo_pending_[n].reset();
  }
  switch (index) {
    case kObjModesOfOperation: {
      const auto mode = static_cast<std::int8_t>(value);
      if (mode != 0 && mode != kModeProfilePosition && mode != kModeHoming) return kSdoAbortValueRange;
      if (mode != static_cast<std::int8_t>(o.value)) {
        sw_extra_ = 0;
        pending_target_.reset();
      }
      o.value = value;
      return 0;
    }
    case kObjHomingMethod: {
      const auto method = static_cast<std::int8_t>(value);
      if (method != 35 && method != 37) return kSdoAbortValueRange;
      o.value = value;
      return 0;
    }
    case kObjControlword:
      o.value = value;
      on_controlword_locked(static_cast<std::uint16_t>(value));
      return 0;
    default: break;
  }
  (void)from_pdo;
  o.value = value;
  return 0;
}

// ------------------------------------------------------ device control ----

void Cia402SimDrive::enter_fault_locked(std::uint16_t code) {
  state_ = State402::kFault;
  vel_ = 0;
  moving_ = false;
  pending_target_.reset();
  target_ = reported_locked();
  od_[key(kObjErrorCode, 0)].value = code;
  od_[key(kObjErrorRegister, 0)].value |= kErrorRegisterGeneric;
  Emergency e;
  e.node = p_.node_id;
  e.code = code;
  e.error_register = static_cast<std::uint8_t>(od_[key(kObjErrorRegister, 0)].value);
  send_locked(make_emcy(e));
}

void Cia402SimDrive::on_controlword_locked(std::uint16_t cw) {
  const std::uint16_t prev = cw_prev_;
  cw_prev_ = cw;
  const Command402 cmd = decode_controlword(cw, prev);
  const State402 before = state_;
  if (cmd == Command402::kFaultReset && state_ == State402::kFault) {
    if (sticky_) return;
    state_ = State402::kSwitchOnDisabled;
    od_[key(kObjErrorCode, 0)].value = 0;
    od_[key(kObjErrorRegister, 0)].value = 0;
    Emergency e;  // "error reset / no error"
    e.node = p_.node_id;
    send_locked(make_emcy(e));
    return;
  }
  state_ = next_state(state_, cmd);
  if (state_ != State402::kOperationEnabled) {
    if (state_ != State402::kQuickStopActive) vel_ = 0;  // brake engaged / power stage off
    if (before == State402::kOperationEnabled) {
      target_ = reported_locked();
      pending_target_.reset();
    }
    sw_extra_ &= static_cast<std::uint16_t>(~kSwSetPointAck);
    return;
  }
  if (before != State402::kOperationEnabled) {
    target_ = reported_locked();  // enabling never moves the axis
    sw_extra_ = kSwTargetReached;
  }
  const auto mode = static_cast<std::int8_t>(od_[key(kObjModesOfOperation, 0)].value);
  const bool rising = (cw & kCwNewSetPoint) != 0 && (prev & kCwNewSetPoint) == 0;
  const bool falling = (cw & kCwNewSetPoint) == 0 && (prev & kCwNewSetPoint) != 0;
  if (mode == kModeHoming) {
    if (rising) {
      // Methods 35/37: the current position becomes the home offset; no motion.
      encoder_offset_ = phys_counts_ - static_cast<double>(as_i32(od_[key(kObjHomeOffset, 0)].value));
      homed_ = true;
      target_ = reported_locked();
      vel_ = 0;
      moving_ = false;
      sw_extra_ = kSwSetPointAck | kSwTargetReached;  // homing attained + target reached
    }
    return;
  }
  if (mode == kModeProfilePosition) {
    if (rising) {
      double t = static_cast<double>(as_i32(od_[key(kObjTargetPosition, 0)].value));
      if ((cw & kCwRelative) != 0) t += target_;
      const std::int32_t lo = limit_min_locked();
      const std::int32_t hi = limit_max_locked();
      sw_extra_ &= static_cast<std::uint16_t>(~kSwInternalLimit);
      if (lo < hi && (t < lo || t > hi)) {
        t = std::clamp(t, static_cast<double>(lo), static_cast<double>(hi));
        sw_extra_ |= kSwInternalLimit;
      }
      if ((cw & kCwChangeImmediately) != 0 || !moving_) {
        target_ = t;
        pending_target_.reset();
      } else {
        pending_target_ = t;
      }
      moving_ = std::abs(target_ - (phys_counts_ - encoder_offset_)) > kTargetWindowCounts || std::abs(vel_) > 0;
      sw_extra_ |= kSwSetPointAck;
      if (moving_) sw_extra_ &= static_cast<std::uint16_t>(~kSwTargetReached);
    } else if (falling) {
      sw_extra_ &= static_cast<std::uint16_t>(~kSwSetPointAck);
    }
  }
}

// --------------------------------------------------------------- motion ----

void Cia402SimDrive::advance_locked(hal::Time now) {
  if (!last_advance_) last_advance_ = now;
  double dt = hal::to_seconds(now - *last_advance_);
  if (dt < 0) dt = 0;
  if (dt > 0.1) dt = 0.1;  // a stalled simulation does not teleport the axis
  last_advance_ = now;
  while (dt > 1e-12) {
    const double h = std::min(dt, kMaxSubstepS);
    integrate_locked(h);
    dt -= h;
  }
  const std::uint32_t consumer = od_[key(kObjHeartbeatConsumer, 1)].value;
  if (powered_ && consumer_armed_ && (consumer & 0xFFFF) != 0 &&
      now - last_consumer_hb_ > std::chrono::milliseconds(consumer & 0xFFFF)) {
    consumer_armed_ = false;  // heartbeat event: EMCY 0x8130, and the axis stops
    if (state_ == State402::kOperationEnabled || state_ == State402::kQuickStopActive ||
        state_ == State402::kSwitchedOn) {
      enter_fault_locked(kEmcyHeartbeatError);
    } else {
      Emergency e;
      e.node = p_.node_id;
      e.code = kEmcyHeartbeatError;
      e.error_register = 0x11;  // generic + communication
      send_locked(make_emcy(e));
    }
  }
  if (powered_ && !silent_) {
    const auto hb_ms = od_[key(kObjHeartbeatProducer, 0)].value;
    if (hb_ms > 0 && nmt_ != NmtState::kBootUp) {
      const auto period = std::chrono::milliseconds(hb_ms);
      if (!last_heartbeat_ || now - *last_heartbeat_ >= period) {
        send_locked(make_heartbeat(p_.node_id, nmt_));
        last_heartbeat_ = (last_heartbeat_ && now - *last_heartbeat_ < 2 * period) ? *last_heartbeat_ + period : now;
      }
    }
    for (int n = 0; n < 2; ++n) {  // event-driven TPDOs: send on change
      const auto comm = static_cast<std::uint16_t>(kObjTpdoComm + n);
      const std::uint32_t cob = od_[key(comm, 1)].value;
      const std::uint32_t type = od_[key(comm, 2)].value;
      if (nmt_ != NmtState::kOperational || (cob & kCobIdDisabled) != 0 || type < 254) continue;
      refresh_locked();
      const auto map = mapping_locked(static_cast<std::uint16_t>(kObjTpdoMap + n));
      std::vector<std::uint32_t> vals;
      for (const PdoMapEntry& e : map) vals.push_back(od_[key(e.index, e.sub)].value);
      const auto f = pack_pdo(cob, map, vals);
      if (f && (!tpdo_last_[n] || !(*tpdo_last_[n] == *f))) {
        send_locked(*f);
        tpdo_last_[n] = *f;
      }
    }
  }
}

void Cia402SimDrive::integrate_locked(double dt) {
  if (state_ == State402::kQuickStopActive) {
    const double dv = p_.quick_stop_decel_counts_s2 * dt;
    vel_ = std::abs(vel_) <= dv ? 0.0 : vel_ - std::copysign(dv, vel_);
    phys_counts_ += vel_ * dt;
    return;
  }
  if (state_ != State402::kOperationEnabled) {
    vel_ = 0;
    return;
  }
  const auto mode = static_cast<std::int8_t>(od_[key(kObjModesOfOperation, 0)].value);
  const bool halt = (cw_prev_ & kCwHalt) != 0;
  const double vmax = std::min<double>(od_[key(kObjProfileVelocity, 0)].value, p_.max_velocity_counts_s);
  const double acc = std::max(1.0, std::min<double>(od_[key(kObjProfileAcceleration, 0)].value, p_.max_acceleration_counts_s2));
  const double dec = std::max(1.0, std::min<double>(od_[key(kObjProfileDeceleration, 0)].value, p_.max_acceleration_counts_s2));
  const double pos = phys_counts_ - encoder_offset_;
  if (mode != kModeProfilePosition || halt || !moving_) {
    const double dv = dec * dt;
    vel_ = std::abs(vel_) <= dv ? 0.0 : vel_ - std::copysign(dv, vel_);
    phys_counts_ += vel_ * dt;
    if (mode == kModeProfilePosition && !moving_ && vel_ == 0) sw_extra_ |= kSwTargetReached;
    return;
  }
  const double d = target_ - pos;
  const double dir = d >= 0 ? 1.0 : -1.0;
  const double v_along = vel_ * dir;
  if (std::abs(d) <= kTargetWindowCounts && std::abs(vel_) <= dec * dt * 2) {
    phys_counts_ = target_ + encoder_offset_;
    vel_ = 0;
    moving_ = false;
    if (pending_target_) {
      target_ = *pending_target_;
      pending_target_.reset();
      moving_ = true;
    } else {
      sw_extra_ |= kSwTargetReached;
    }
    return;
  }
  double v = vel_;
  if (v_along < 0) {
    v += dir * dec * dt;  // moving away: brake first
  } else {
    // Trapezoid: accelerate up to vmax, and never faster than the speed from which we can
    // still stop at the target with `dec` (v^2 = 2 * dec * |d|).
    const double v_stop = std::sqrt(2 * dec * std::abs(d));
    v = dir * std::min({std::abs(v) + acc * dt, vmax, std::max(v_stop, std::abs(v) - dec * dt)});
  }
  if (std::abs(v) > vmax) v = std::copysign(vmax, v);  // 0x6081 lowered while moving
  double step = v * dt;
  if (std::abs(step) > std::abs(d) && v * dir > 0) step = d;  // do not pass the target
  phys_counts_ += step;
  vel_ = v;
  peak_vel_ = std::max(peak_vel_, std::abs(vel_));
}

// -------------------------------------------------------- fault injection ----

void Cia402SimDrive::set_silent(bool silent) {
  std::lock_guard<std::mutex> l(m_);
  silent_ = silent;
}

void Cia402SimDrive::inject_fault(std::uint16_t code) {
  std::lock_guard<std::mutex> l(m_);
  enter_fault_locked(code);
}

void Cia402SimDrive::set_sticky_fault(bool sticky) {
  std::lock_guard<std::mutex> l(m_);
  sticky_ = sticky;
}

void Cia402SimDrive::nudge(double counts) {
  std::lock_guard<std::mutex> l(m_);
  phys_counts_ += counts;
}

// ---------------------------------------------------------- introspection ----

std::int32_t Cia402SimDrive::position_counts() const {
  std::lock_guard<std::mutex> l(m_);
  return reported_locked();
}
double Cia402SimDrive::velocity_counts_s() const {
  std::lock_guard<std::mutex> l(m_);
  return vel_;
}
State402 Cia402SimDrive::state() const {
  std::lock_guard<std::mutex> l(m_);
  return state_;
}
NmtState Cia402SimDrive::nmt_state() const {
  std::lock_guard<std::mutex> l(m_);
  return nmt_;
}
bool Cia402SimDrive::homed() const {
  std::lock_guard<std::mutex> l(m_);
  return homed_;
}
std::uint16_t Cia402SimDrive::statusword() const {
  std::lock_guard<std::mutex> l(m_);
  return static_cast<std::uint16_t>(statusword_bits(state_) | kSwRemote | sw_extra_);
}
std::int8_t Cia402SimDrive::mode() const {
  std::lock_guard<std::mutex> l(m_);
  return static_cast<std::int8_t>(od_.at(key(kObjModesOfOperation, 0)).value);
}
std::uint16_t Cia402SimDrive::heartbeat_ms() const {
  std::lock_guard<std::mutex> l(m_);
  return static_cast<std::uint16_t>(od_.at(key(kObjHeartbeatProducer, 0)).value);
}
std::uint64_t Cia402SimDrive::sdo_requests() const {
  std::lock_guard<std::mutex> l(m_);
  return sdo_requests_;
}
double Cia402SimDrive::peak_velocity_counts_s() const {
  std::lock_guard<std::mutex> l(m_);
  return peak_vel_;
}
void Cia402SimDrive::reset_peak_velocity() {
  std::lock_guard<std::mutex> l(m_);
  peak_vel_ = 0;
}

}  // namespace att::drivers::canopen
