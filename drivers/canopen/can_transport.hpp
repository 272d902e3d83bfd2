#pragma once
// CAN transport: send / receive classic CAN frames (CAN 2.0A/B, up to 8 data bytes).
//
// Two implementations:
//   * SocketCanTransport (socketcan.hpp): Linux CAN_RAW socket on an interface by name
//     (can0, vcan0). Needs a kernel with CAN (AF_CAN); elsewhere the constructor
//     throws std::runtime_error with a clear message.
//   * InProcBus / its endpoints (inproc_bus.hpp): a user-space bus for the simulator
//     and the tests, with fault injection.
//
// Contract (both implementations):
//   * send() never blocks for long: a full transmit queue gives TxStatus::kBusy.
//   * receive() blocks at most `timeout` (0 = poll). A frame's `stamp` is the
//     monotonic (hal::Clock) receive time, taken by the kernel where possible.
//   * A frame never comes back to the endpoint/socket that sent it.
//   * Error frames (frame.error == true, id = CAN_ERR_* class bits as in
//     linux/can/error.h, data as there) are delivered by receive() only if
//     set_error_reporting(true); the transport tracks the bus state from them either way
//     where it can (bus_state()).
//   * Filters: a frame passes if any filter matches ((id ^ f.id) & f.mask) == 0 and the
//     IDE flag matches; an empty filter list passes everything.
//   * Thread safety: one thread may send while another receives; set_filters() and
//     set_error_reporting() from the receiving thread. bus_state()/counters() from any.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/time.hpp"

namespace att::drivers::canopen {

inline constexpr std::uint32_t kCanSffMask = 0x7FFu;       ///< 11-bit identifier
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFu;  ///< 29-bit identifier

struct CanFrame {
  std::uint32_t id = 0;     ///< 11- or 29-bit identifier (no flag bits)
  bool extended = false;    ///< 29-bit (IDE)
  bool rtr = false;         ///< remote transmission request
  bool error = false;       ///< error frame (id = error class bits)
  std::uint8_t dlc = 0;     ///< 0..8
  std::array<std::uint8_t, 8> data{};
  hal::Time stamp{};        ///< receive time (monotonic); unset on send

  bool operator==(const CanFrame& o) const {
    return id == o.id && extended == o.extended && rtr == o.rtr && error == o.error && dlc == o.dlc &&
           data == o.data;
  }
};

/// Acceptance filter (SocketCAN CAN_RAW_FILTER semantics, incl. IDE match).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

/// Bus state of the local controller (ISO 11898-1 fault confinement).
enum class BusState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff };

inline const char* to_string(BusState s) {
  switch (s) {
    case BusState::kErrorActive: return "error-active";
    case BusState::kErrorWarning: return "error-warning";
    case BusState::kErrorPassive: return "error-passive";
    case BusState::kBusOff: return "bus-off";
  }
  return "?";
}

enum class TxStatus : std::uint8_t {
  kOk,
  kBusy,    ///< transmit queue full (ENOBUFS); retry later
  kBusOff,  ///< controller is bus-off; nothing is sent
  kError,   ///< other failure (interface down, closed)
};

enum class RxStatus : std::uint8_t {
  kOk,       ///< out holds a frame (data or, if enabled, error frame)
  kTimeout,  ///< nothing within the timeout
  kError,    ///< transport failure (closed, interface gone)
};

struct TransportCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_errors = 0;     ///< send() != kOk
  std::uint64_t rx_overruns = 0;   ///< frames dropped because the receive queue was full
  std::uint64_t error_frames = 0;  ///< error frames seen (reported or not)
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  virtual TxStatus send(const CanFrame& frame) = 0;
  virtual RxStatus receive(CanFrame& out, hal::Duration timeout) = 0;
  virtual void set_filters(const std::vector<CanFilter>& filters) = 0;
  virtual void set_error_reporting(bool on) = 0;
  virtual BusState bus_state() const = 0;
  virtual TransportCounters counters() const = 0;
  /// "socketcan:vcan0", "inproc:drive1" ...
  virtual std::string name() const = 0;
};

// ------------------------------------------------------------ error frames ----
// Pure decoding of a SocketCAN error frame (linux/can/error.h layout), so the in-process
// bus and SocketCAN report the same way.

/// Error class bits (frame.id of an error frame), as in linux/can/error.h.
inline constexpr std::uint32_t kCanErrTxTimeout = 0x001;
inline constexpr std::uint32_t kCanErrLostArb = 0x002;
inline constexpr std::uint32_t kCanErrCrtl = 0x004;
inline constexpr std::uint32_t kCanErrProt = 0x008;
inline constexpr std::uint32_t kCanErrTrx = 0x010;
inline constexpr std::uint32_t kCanErrAck = 0x020;
inline constexpr std::uint32_t kCanErrBusOff = 0x040;
inline constexpr std::uint32_t kCanErrBusError = 0x080;
inline constexpr std::uint32_t kCanErrRestarted = 0x100;
/// data[1] controller status bits (with kCanErrCrtl).
inline constexpr std::uint8_t kCanErrCrtlRxOverflow = 0x01;
inline constexpr std::uint8_t kCanErrCrtlTxOverflow = 0x02;
inline constexpr std::uint8_t kCanErrCrtlRxWarning = 0x04;
inline constexpr std::uint8_t kCanErrCrtlTxWarning = 0x08;
inline constexpr std::uint8_t kCanErrCrtlRxPassive = 0x10;
inline constexpr std::uint8_t kCanErrCrtlTxPassive = 0x20;
inline constexpr std::uint8_t kCanErrCrtlActive = 0x40;

struct ErrorFrameInfo {
  bool bus_off = false;
  bool restarted = false;      ///< controller left bus-off (back to error-active)
  bool passive = false;
  bool warning = false;
  bool back_to_active = false;
  bool rx_overflow = false;
  bool no_ack = false;
  bool protocol = false;
  std::uint8_t tx_error_count = 0;  ///< data[6]
  std::uint8_t rx_error_count = 0;  ///< data[7]
};

/// Decodes an error frame (frame.error must be true; otherwise returns all-false).
ErrorFrameInfo decode_error_frame(const CanFrame& frame);
/// Next bus state given the current one and an error frame.
BusState next_bus_state(BusState current, const ErrorFrameInfo& info);
/// Builds the error frame the kernel would send for a state change (for the fakes).
CanFrame make_error_frame(BusState new_state);

/// Human-readable one-line dump, candump style: "601 [8] 40 41 60 00 00 00 00 00".
std::string to_string(const CanFrame& f);

}  // namespace att::drivers::canopen
