#pragma once
// CANopen (CiA 301) and CiA 402 wire format: pure encode/decode, no I/O, no clocks.
// All multi-byte values are little-endian. Node-ids 1..127. Default COB-IDs (CiA 301
// pre-defined connection set):
//
//   NMT      0x000        [cmd, node]         cmd: 01 start, 02 stop, 80 pre-op,
//                                              81 reset node, 82 reset communication
//   SYNC     0x080        []  or [counter]
//   EMCY     0x080+N      [code LE16, error register (0x1001), manufacturer data x5]
//   TPDO1..4 0x180/0x280/0x380/0x480 + N      (drive -> master)
//   RPDO1..4 0x200/0x300/0x400/0x500 + N      (master -> drive)
//   SDO tx   0x580+N      (server -> client, the response)
//   SDO rx   0x600+N      (client -> server, the request)
//   NMT EC   0x700+N      [state]             00 boot-up, 04 stopped, 05 operational,
//                                              7F pre-operational (heartbeat)
//
// SDO (expedited only; 8 bytes: cmd, index LE16, subindex, data LE32):
//   download request  2F/2B/27/23 (1/2/3/4 bytes; 0x22 = size not indicated)  -> 60
//   upload request    40                        -> 4F/4B/47/43 (1/2/3/4 bytes; 0x42 = 4)
//   abort             80 + abort code LE32 (either direction)
#include <cstdint>
#include <optional>
#include <vector>

#include "drivers/canopen/can_transport.hpp"

namespace att::drivers::canopen {

// ---------------------------------------------------------------- COB-IDs ----
inline constexpr std::uint32_t kCobNmt = 0x000;
inline constexpr std::uint32_t kCobSync = 0x080;
inline constexpr std::uint32_t kCobEmcy = 0x080;
inline constexpr std::uint32_t kCobTpdo1 = 0x180;
inline constexpr std::uint32_t kCobRpdo1 = 0x200;
inline constexpr std::uint32_t kCobTpdo2 = 0x280;
inline constexpr std::uint32_t kCobRpdo2 = 0x300;
inline constexpr std::uint32_t kCobSdoTx = 0x580;
inline constexpr std::uint32_t kCobSdoRx = 0x600;
inline constexpr std::uint32_t kCobHeartbeat = 0x700;
inline constexpr std::uint32_t kCobIdDisabled = 0x80000000u;  ///< PDO COB-ID bit 31

enum class CobFunction : std::uint8_t { kNmt, kSync, kEmcy, kTpdo, kRpdo, kSdoTx, kSdoRx, kHeartbeat, kOther };

struct CobInfo {
  CobFunction function = CobFunction::kOther;
  std::uint8_t node = 0;      ///< 0 for NMT / SYNC
  std::uint8_t pdo = 0;       ///< 1..4 for PDOs
};
/// Classifies an 11-bit identifier by the pre-defined connection set.
CobInfo classify(const CanFrame& f);

// -------------------------------------------------------------------- NMT ----
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
const char* to_string(NmtState s);

CanFrame make_nmt(NmtCommand cmd, std::uint8_t node /* 0 = all */);
struct NmtMessage {
  NmtCommand command;
  std::uint8_t node;
};
std::optional<NmtMessage> parse_nmt(const CanFrame& f);

CanFrame make_heartbeat(std::uint8_t node, NmtState state);
struct Heartbeat {
  std::uint8_t node;
  NmtState state;
};
/// Boot-up is a heartbeat with state kBootUp. Rejects unknown states and bad lengths.
std::optional<Heartbeat> parse_heartbeat(const CanFrame& f);

// ------------------------------------------------------------------- SYNC ----
CanFrame make_sync(std::optional<std::uint8_t> counter = std::nullopt);
bool is_sync(const CanFrame& f);

// ------------------------------------------------------------------- EMCY ----
struct Emergency {
  std::uint8_t node = 0;
  std::uint16_t code = 0;            ///< 0x0000 = error reset / no error
  std::uint8_t error_register = 0;   ///< object 0x1001
  std::array<std::uint8_t, 5> manufacturer{};
};
CanFrame make_emcy(const Emergency& e);
std::optional<Emergency> parse_emcy(const CanFrame& f);

// -------------------------------------------------------------------- SDO ----
inline constexpr std::uint32_t kSdoAbortToggle = 0x05030000;
inline constexpr std::uint32_t kSdoAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kSdoAbortCommand = 0x05040001;
inline constexpr std::uint32_t kSdoAbortWriteOnly = 0x06010001;
inline constexpr std::uint32_t kSdoAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kSdoAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kSdoAbortNoMapping = 0x06040041;
inline constexpr std::uint32_t kSdoAbortLength = 0x06070010;
inline constexpr std::uint32_t kSdoAbortNoSubindex = 0x06090011;
inline constexpr std::uint32_t kSdoAbortValueRange = 0x06090030;
inline constexpr std::uint32_t kSdoAbortGeneral = 0x08000000;
inline constexpr std::uint32_t kSdoAbortDeviceState = 0x08000022;

enum class SdoKind : std::uint8_t {
  kDownloadRequest,   ///< client -> server: write value
  kDownloadResponse,  ///< server -> client: 0x60
  kUploadRequest,     ///< client -> server: read
  kUploadResponse,    ///< server -> client: value
  kAbort,             ///< either direction
};

struct SdoMessage {
  SdoKind kind = SdoKind::kAbort;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t value = 0;      ///< data (LE) or abort code
  std::uint8_t size = 0;        ///< 1..4 for expedited data; 0 = not indicated
};

CanFrame make_sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                           std::uint8_t size);
CanFrame make_sdo_upload_request(std::uint8_t node, std::uint16_t index, std::uint8_t sub);
CanFrame make_sdo_download_response(std::uint8_t node, std::uint16_t index, std::uint8_t sub);
CanFrame make_sdo_upload_response(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                  std::uint8_t size);
/// to_server: true for a client's abort (on 0x600+N), false for the server's (0x580+N).
CanFrame make_sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                        bool to_server);
/// Parses an expedited SDO frame on 0x580+N / 0x600+N (8 bytes). Segmented/block
/// transfers, bad lengths and unknown command specifiers give nullopt.
std::optional<SdoMessage> parse_sdo(const CanFrame& f);
const char* sdo_abort_text(std::uint32_t code);

// -------------------------------------------------------------------- PDO ----
/// A mapping entry as written to 0x1600+/0x1A00+: index<<16 | sub<<8 | bits.
constexpr std::uint32_t pdo_map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}
struct PdoMapEntry {
  std::uint16_t index;
  std::uint8_t sub;
  std::uint8_t bits;  ///< 8, 16 or 32
};
PdoMapEntry decode_pdo_map_entry(std::uint32_t raw);

/// Packs values (raw, little-endian, truncated to each entry's width) by the mapping.
/// Returns nullopt if the mapping exceeds 64 bits or has a width other than 8/16/32.
std::optional<CanFrame> pack_pdo(std::uint32_t cob_id, const std::vector<PdoMapEntry>& map,
                                 const std::vector<std::uint32_t>& values);
/// Unpacks by the mapping; nullopt if the frame is shorter than the mapping.
std::optional<std::vector<std::uint32_t>> unpack_pdo(const CanFrame& f, const std::vector<PdoMapEntry>& map);

// ---------------------------------------------------------------- CiA 402 ----
inline constexpr std::uint16_t kObjDeviceType = 0x1000;
inline constexpr std::uint16_t kObjErrorRegister = 0x1001;
inline constexpr std::uint16_t kObjHeartbeatConsumer = 0x1016;  ///< sub n: node << 16 | time_ms
inline constexpr std::uint16_t kObjHeartbeatProducer = 0x1017;
inline constexpr std::uint16_t kEmcyHeartbeatError = 0x8130;  ///< life guard / heartbeat error
inline constexpr std::uint16_t kObjRpdoComm = 0x1400;
inline constexpr std::uint16_t kObjRpdoMap = 0x1600;
inline constexpr std::uint16_t kObjTpdoComm = 0x1800;
inline constexpr std::uint16_t kObjTpdoMap = 0x1A00;
inline constexpr std::uint16_t kObjErrorCode = 0x603F;
inline constexpr std::uint16_t kObjControlword = 0x6040;
inline constexpr std::uint16_t kObjStatusword = 0x6041;
inline constexpr std::uint16_t kObjModesOfOperation = 0x6060;
inline constexpr std::uint16_t kObjModesDisplay = 0x6061;
inline constexpr std::uint16_t kObjPositionActual = 0x6064;
inline constexpr std::uint16_t kObjVelocityActual = 0x606C;
inline constexpr std::uint16_t kObjTargetPosition = 0x607A;
inline constexpr std::uint16_t kObjHomeOffset = 0x607C;
inline constexpr std::uint16_t kObjSoftwareLimits = 0x607D;
inline constexpr std::uint16_t kObjProfileVelocity = 0x6081;
inline constexpr std::uint16_t kObjProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kObjProfileDeceleration = 0x6084;
inline constexpr std::uint16_t kObjHomingMethod = 0x6098;
inline constexpr std::uint16_t kObjHomingSpeeds = 0x6099;
inline constexpr std::uint16_t kObjHomingAcceleration = 0x609A;
inline constexpr std::uint16_t kObjSupportedModes = 0x6502;
inline constexpr std::uint32_t kDeviceTypeDrive = 0x0192;  ///< low 16 bits of 0x1000

inline constexpr std::int8_t kModeProfilePosition = 1;
inline constexpr std::int8_t kModeProfileVelocity = 3;
inline constexpr std::int8_t kModeHoming = 6;
inline constexpr std::int8_t kModeCyclicSyncPosition = 8;
inline constexpr std::int8_t kHomingCurrentPosition = 37;  ///< "current position is home" (35 in older profiles)

// Statusword bits.
inline constexpr std::uint16_t kSwReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kSwOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kSwFault = 1u << 3;
inline constexpr std::uint16_t kSwVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kSwQuickStop = 1u << 5;
inline constexpr std::uint16_t kSwSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kSwWarning = 1u << 7;
inline constexpr std::uint16_t kSwRemote = 1u << 9;
inline constexpr std::uint16_t kSwTargetReached = 1u << 10;
inline constexpr std::uint16_t kSwInternalLimit = 1u << 11;
inline constexpr std::uint16_t kSwSetPointAck = 1u << 12;   ///< pp mode; homing attained in homing mode
inline constexpr std::uint16_t kSwFollowingError = 1u << 13;  ///< pp mode; homing error in homing mode

// Controlword values and bits.
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;
inline constexpr std::uint16_t kCwNewSetPoint = 1u << 4;       ///< pp; homing start in homing mode
inline constexpr std::uint16_t kCwChangeImmediately = 1u << 5;
inline constexpr std::uint16_t kCwRelative = 1u << 6;
inline constexpr std::uint16_t kCwHalt = 1u << 8;

enum class State402 : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};
const char* to_string(State402 s);
/// Decodes the statusword (masks 0x4F / 0x6F per CiA 402).
State402 decode_statusword(std::uint16_t sw);
/// Statusword state bits (low byte pattern) for a state, with voltage-enabled where the
/// state implies it. Used by the simulated drive.
std::uint16_t statusword_bits(State402 s);

/// Controlword command decoded by a drive (CiA 402 device control commands).
enum class Command402 : std::uint8_t {
  kShutdown, kSwitchOn, kEnableOperation, kDisableVoltage, kQuickStop, kDisableOperation, kFaultReset, kNone,
};
/// prev_cw is needed for the fault-reset rising edge of bit 7.
Command402 decode_controlword(std::uint16_t cw, std::uint16_t prev_cw);
/// Next state of the device state machine for a command (transitions 2..16); returns
/// `s` unchanged when the command does not apply in that state.
State402 next_state(State402 s, Command402 c);
/// The controlword a master sends to move one step from `s` towards Operation enabled
/// (fault: fault reset; the caller produces the rising edge by sending 0 first).
std::uint16_t controlword_towards_enabled(State402 s);

}  // namespace att::drivers::canopen
