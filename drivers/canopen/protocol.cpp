#include "drivers/canopen/protocol.hpp"

namespace att::drivers::canopen {

namespace {
void put_le16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_le16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get_le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
CanFrame frame(std::uint32_t id, std::uint8_t dlc) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  return f;
}
bool plain(const CanFrame& f) { return !f.error && !f.extended && !f.rtr; }
std::uint32_t mask_bytes(std::uint32_t v, std::uint8_t size) {
  return size >= 4 || size == 0 ? v : (v & ((1u << (8 * size)) - 1u));
}
}  // namespace

CobInfo classify(const CanFrame& f) {
  CobInfo c;
  if (!plain(f)) return c;
  const std::uint32_t id = f.id;
  if (id == kCobNmt) return {CobFunction::kNmt, 0, 0};
  if (id == kCobSync) return {CobFunction::kSync, 0, 0};
  const std::uint32_t fn = id & 0x780;
  const auto node = static_cast<std::uint8_t>(id & 0x7F);
  if (node == 0) return c;
  switch (fn) {
    case 0x080: return {CobFunction::kEmcy, node, 0};
    case 0x180: return {CobFunction::kTpdo, node, 1};
    case 0x280: return {CobFunction::kTpdo, node, 2};
    case 0x380: return {CobFunction::kTpdo, node, 3};
    case 0x480: return {CobFunction::kTpdo, node, 4};
    case 0x200: return {CobFunction::kRpdo, node, 1};
    case 0x300: return {CobFunction::kRpdo, node, 2};
    case 0x400: return {CobFunction::kRpdo, node, 3};
    case 0x500: return {CobFunction::kRpdo, node, 4};
    case 0x580: return {CobFunction::kSdoTx, node, 0};
    case 0x600: return {CobFunction::kSdoRx, node, 0};
    case 0x700: return {CobFunction::kHeartbeat, node, 0};
    default: return c;
  }
}

const char* to_string(NmtState s) {
  switch (s) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "?";
}

CanFrame make_nmt(NmtCommand cmd, std::uint8_t node) {
  CanFrame f = frame(kCobNmt, 2);
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node;
  return f;
}

std::optional<NmtMessage> parse_nmt(const CanFrame& f) {
  if (!plain(f) || f.id != kCobNmt || f.dlc != 2 || f.data[1] > 127) return std::nullopt;
  switch (f.data[0]) {
    case 0x01: case 0x02: case 0x80: case 0x81: case 0x82:
      return NmtMessage{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default: return std::nullopt;
  }
}

CanFrame make_heartbeat(std::uint8_t node, NmtState state) {
  CanFrame f = frame(kCobHeartbeat + node, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

std::optional<Heartbeat> parse_heartbeat(const CanFrame& f) {
  const CobInfo c = classify(f);
  if (c.function != CobFunction::kHeartbeat || f.dlc != 1) return std::nullopt;
  const std::uint8_t s = f.data[0] & 0x7F;  // bit 7 is the (legacy node guarding) toggle bit
  switch (s) {
    case 0x00: case 0x04: case 0x05: case 0x7F: return Heartbeat{c.node, static_cast<NmtState>(s)};
    default: return std::nullopt;
  }
}

CanFrame make_sync(std::optional<std::uint8_t> counter) {
  CanFrame f = frame(kCobSync, counter ? 1 : 0);
  if (counter) f.data[0] = *counter;
  return f;
}

bool is_sync(const CanFrame& f) { return plain(f) && f.id == kCobSync && f.dlc <= 1; }

CanFrame make_emcy(const Emergency& e) {
  CanFrame f = frame(kCobEmcy + e.node, 8);
  put_le16(&f.data[0], e.code);
  f.data[2] = e.error_register;
  for (int i = 0; i < 5; ++i) f.data[3 + i] = e.manufacturer[i];
  return f;
}

std::optional<Emergency> parse_emcy(const CanFrame& f) {
  const CobInfo c = classify(f);
  if (c.function != CobFunction::kEmcy || f.dlc != 8) return std::nullopt;
  Emergency e;
  e.node = c.node;
  e.code = get_le16(&f.data[0]);
  e.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) e.manufacturer[i] = f.data[3 + i];
  return e;
}

// ---------------------------------------------------------------------- SDO ----

namespace {
// An SDO frame with its command specifier and multiplexer (index, subindex) filled in.
CanFrame sdo_frame(std::uint32_t cob, std::uint8_t command, std::uint16_t index, std::uint8_t sub) {
  CanFrame f = frame(cob, 8);
  f.data[0] = command;
  put_le16(&f.data[1], index);
  f.data[3] = sub;
  return f;
}
}  // namespace

CanFrame make_sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                           std::uint8_t size) {
  if (size < 1 || size > 4) size = 4;
  const auto command = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));  // 2F/2B/27/23
  CanFrame f = sdo_frame(kCobSdoRx + node, command, index, sub);
  put_le32(&f.data[4], mask_bytes(value, size));
  return f;
}

CanFrame make_sdo_upload_request(std::uint8_t node, std::uint16_t index, std::uint8_t sub) {
  return sdo_frame(kCobSdoRx + node, 0x40, index, sub);
}

CanFrame make_sdo_download_response(std::uint8_t node, std::uint16_t index, std::uint8_t sub) {
  return sdo_frame(kCobSdoTx + node, 0x60, index, sub);
}

CanFrame make_sdo_upload_response(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                  std::uint8_t size) {
  if (size < 1 || size > 4) size = 4;
  const auto command = static_cast<std::uint8_t>(0x43 | ((4 - size) << 2));  // 4F/4B/47/43
  CanFrame f = sdo_frame(kCobSdoTx + node, command, index, sub);
  put_le32(&f.data[4], mask_bytes(value, size));
  return f;
}

CanFrame make_sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                        bool to_server) {
  CanFrame f = sdo_frame((to_server ? kCobSdoRx : kCobSdoTx) + node, 0x80, index, sub);
  put_le32(&f.data[4], code);
  return f;
}

std::optional<SdoMessage> parse_sdo(const CanFrame& f) {
  const CobInfo c = classify(f);
  if ((c.function != CobFunction::kSdoRx && c.function != CobFunction::kSdoTx) || f.dlc != 8) return std::nullopt;
  const bool request = c.function == CobFunction::kSdoRx;
  SdoMessage m;
  const std::uint8_t cmd = f.data[0];
  m.index = get_le16(&f.data[1]);
  m.subindex = f.data[3];
  const std::uint32_t raw = get_le32(&f.data[4]);
  const std::uint8_t ccs = cmd >> 5;
  if (cmd == 0x80) {
    m.kind = SdoKind::kAbort;
    m.value = raw;
    return m;
  }
  // Expedited transfers: e (bit 1) set. s (bit 0) = size indicated, n (bits 2..3) = 4 - size.
  const bool expedited = (cmd & 0x02) != 0;
  const bool size_indicated = (cmd & 0x01) != 0;
  const std::uint8_t n = (cmd >> 2) & 0x03;
  if (request) {
    if (ccs == 1) {  // initiate download
      if (!expedited || (cmd & 0x10) != 0) return std::nullopt;  // segmented not supported
      m.kind = SdoKind::kDownloadRequest;
      m.size = size_indicated ? static_cast<std::uint8_t>(4 - n) : 0;
      m.value = mask_bytes(raw, m.size);
      return m;
    }
    if (ccs == 2 && (cmd & 0x1F) == 0) {
      m.kind = SdoKind::kUploadRequest;
      return m;
    }
    return std::nullopt;
  }
  // server -> client
  if (cmd == 0x60) {
    m.kind = SdoKind::kDownloadResponse;
    return m;
  }
  if (ccs == 2) {  // initiate upload response
    if (!expedited || (cmd & 0x10) != 0) return std::nullopt;
    m.kind = SdoKind::kUploadResponse;
    m.size = size_indicated ? static_cast<std::uint8_t>(4 - n) : 0;
    m.value = mask_bytes(raw, m.size);
    return m;
  }
  return std::nullopt;
}

const char* sdo_abort_text(std::uint32_t code) {
  switch (code) {
    case kSdoAbortToggle: return "toggle bit not alternated";
    case kSdoAbortTimeout: return "SDO protocol timed out";
    case kSdoAbortCommand: return "command specifier not valid or unknown";
    case kSdoAbortWriteOnly: return "attempt to read a write only object";
    case kSdoAbortReadOnly: return "attempt to write a read only object";
    case kSdoAbortNoObject: return "object does not exist in the object dictionary";
    case kSdoAbortNoMapping: return "object cannot be mapped to the PDO";
    case kSdoAbortLength: return "data type does not match, length of service parameter does not match";
    case kSdoAbortNoSubindex: return "sub-index does not exist";
    case kSdoAbortValueRange: return "invalid value for parameter";
    case kSdoAbortGeneral: return "general error";
    case kSdoAbortDeviceState: return "data cannot be transferred because of the present device state";
    default: return "unknown abort code";
  }
}

// ---------------------------------------------------------------------- PDO ----

PdoMapEntry decode_pdo_map_entry(std::uint32_t raw) {
  return {static_cast<std::uint16_t>(raw >> 16), static_cast<std::uint8_t>(raw >> 8), static_cast<std::uint8_t>(raw)};
}

std::optional<CanFrame> pack_pdo(std::uint32_t cob_id, const std::vector<PdoMapEntry>& map,
                                 const std::vector<std::uint32_t>& values) {
  if (values.size() != map.size()) return std::nullopt;
  CanFrame f = frame(cob_id & kCanSffMask, 0);
  std::size_t off = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const std::size_t nbytes = map[i].bits / 8;
    if ((map[i].bits != 8 && map[i].bits != 16 && map[i].bits != 32) || off + nbytes > 8) return std::nullopt;
    for (std::size_t b = 0; b < nbytes; ++b) f.data[off + b] = static_cast<std::uint8_t>(values[i] >> (8 * b));
    off += nbytes;
  }
  f.dlc = static_cast<std::uint8_t>(off);
  return f;
}

std::optional<std::vector<std::uint32_t>> unpack_pdo(const CanFrame& f, const std::vector<PdoMapEntry>& map) {
  std::vector<std::uint32_t> out;
  out.reserve(map.size());
  std::size_t off = 0;
  for (const PdoMapEntry& e : map) {
    const std::size_t nbytes = e.bits / 8;
    if ((e.bits != 8 && e.bits != 16 && e.bits != 32) || off + nbytes > f.dlc) return std::nullopt;
    std::uint32_t v = 0;
    for (std::size_t b = 0; b < nbytes; ++b) v |= static_cast<std::uint32_t>(f.data[off + b]) << (8 * b);
    out.push_back(v);
    off += nbytes;
  }
  return out;
}

// ------------------------------------------------------------------ CiA 402 ----

const char* to_string(State402 s) {
  switch (s) {
    case State402::kNotReadyToSwitchOn: return "not ready to switch on";
    case State402::kSwitchOnDisabled: return "switch on disabled";
    case State402::kReadyToSwitchOn: return "ready to switch on";
    case State402::kSwitchedOn: return "switched on";
    case State402::kOperationEnabled: return "operation enabled";
    case State402::kQuickStopActive: return "quick stop active";
    case State402::kFaultReactionActive: return "fault reaction active";
    case State402::kFault: return "fault";
    case State402::kUnknown: return "unknown";
  }
  return "?";
}

State402 decode_statusword(std::uint16_t sw) {
  switch (sw & 0x4F) {
    case 0x00: return State402::kNotReadyToSwitchOn;
    case 0x40: return State402::kSwitchOnDisabled;
    case 0x0F: return State402::kFaultReactionActive;
    case 0x08: return State402::kFault;
    default: break;
  }
  switch (sw & 0x6F) {
    case 0x21: return State402::kReadyToSwitchOn;
    case 0x23: return State402::kSwitchedOn;
    case 0x27: return State402::kOperationEnabled;
    case 0x07: return State402::kQuickStopActive;
    default: return State402::kUnknown;
  }
}

std::uint16_t statusword_bits(State402 s) {
  switch (s) {
    case State402::kNotReadyToSwitchOn: return 0x0000;
    case State402::kSwitchOnDisabled: return 0x0040;
    case State402::kReadyToSwitchOn: return 0x0021;
    case State402::kSwitchedOn: return 0x0023 | kSwVoltageEnabled;
    case State402::kOperationEnabled: return 0x0027 | kSwVoltageEnabled;
    case State402::kQuickStopActive: return 0x0007 | kSwVoltageEnabled;
    case State402::kFaultReactionActive: return 0x000F;
    case State402::kFault: return 0x0008;
    case State402::kUnknown: return 0x0000;
  }
  return 0;
}

Command402 decode_controlword(std::uint16_t cw, std::uint16_t prev_cw) {
  if ((cw & kCwFaultReset) != 0) {
    return (prev_cw & kCwFaultReset) == 0 ? Command402::kFaultReset : Command402::kNone;
  }
  if ((cw & 0x02) == 0) return Command402::kDisableVoltage;          // xxxx xx0x
  if ((cw & 0x06) == 0x02) return Command402::kQuickStop;            // xxxx x01x
  if ((cw & 0x07) == 0x06) return Command402::kShutdown;             // xxxx x110
  if ((cw & 0x0F) == 0x07) return Command402::kSwitchOn;             // xxxx 0111 (also disable operation)
  if ((cw & 0x0F) == 0x0F) return Command402::kEnableOperation;      // xxxx 1111
  return Command402::kNone;
}

State402 next_state(State402 s, Command402 c) {
  using S = State402;
  using C = Command402;
  switch (s) {
    case S::kSwitchOnDisabled:
      if (c == C::kShutdown) return S::kReadyToSwitchOn;  // 2
      return s;
    case S::kReadyToSwitchOn:
      if (c == C::kSwitchOn) return S::kSwitchedOn;  // 3
      if (c == C::kEnableOperation) return S::kSwitchedOn;  // 3 (many drives go on to 4 next cycle)
      if (c == C::kDisableVoltage || c == C::kQuickStop) return S::kSwitchOnDisabled;  // 7
      return s;
    case S::kSwitchedOn:
      if (c == C::kEnableOperation) return S::kOperationEnabled;  // 4
      if (c == C::kShutdown) return S::kReadyToSwitchOn;          // 6
      if (c == C::kDisableVoltage || c == C::kQuickStop) return S::kSwitchOnDisabled;  // 10
      return s;
    case S::kOperationEnabled:
      if (c == C::kSwitchOn || c == C::kDisableOperation) return S::kSwitchedOn;  // 5
      if (c == C::kShutdown) return S::kReadyToSwitchOn;                          // 8
      if (c == C::kDisableVoltage) return S::kSwitchOnDisabled;                   // 9
      if (c == C::kQuickStop) return S::kQuickStopActive;                         // 11
      return s;
    case S::kQuickStopActive:
      if (c == C::kEnableOperation) return S::kOperationEnabled;  // 16
      if (c == C::kDisableVoltage) return S::kSwitchOnDisabled;   // 12
      return s;
    case S::kFault:
      if (c == C::kFaultReset) return S::kSwitchOnDisabled;  // 15
      return s;
    default: return s;
  }
}

std::uint16_t controlword_towards_enabled(State402 s) {
  switch (s) {
    case State402::kSwitchOnDisabled: return kCwShutdown;
    case State402::kReadyToSwitchOn: return kCwSwitchOn;
    case State402::kSwitchedOn: return kCwEnableOperation;
    case State402::kOperationEnabled: return kCwEnableOperation;
    case State402::kQuickStopActive: return kCwEnableOperation;
    case State402::kFault: return kCwFaultReset;
    case State402::kFaultReactionActive: return kCwDisableVoltage;  // wait; reaction ends in fault
    default: return kCwDisableVoltage;
  }
}

}  // namespace att::drivers::canopen
