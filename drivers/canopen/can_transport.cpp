#include "drivers/canopen/can_transport.hpp"

#include <cstdio>

namespace att::drivers::canopen {

ErrorFrameInfo decode_error_frame(const CanFrame& f) {
  ErrorFrameInfo i;
  if (!f.error) return i;
  i.bus_off = (f.id & kCanErrBusOff) != 0;
  i.restarted = (f.id & kCanErrRestarted) != 0;
  i.no_ack = (f.id & kCanErrAck) != 0;
  i.protocol = (f.id & kCanErrProt) != 0;
  if ((f.id & kCanErrCrtl) != 0 && f.dlc >= 2) {
    const std::uint8_t c = f.data[1];
    i.rx_overflow = (c & (kCanErrCrtlRxOverflow | kCanErrCrtlTxOverflow)) != 0;
    i.warning = (c & (kCanErrCrtlRxWarning | kCanErrCrtlTxWarning)) != 0;
    i.passive = (c & (kCanErrCrtlRxPassive | kCanErrCrtlTxPassive)) != 0;
    i.back_to_active = (c & kCanErrCrtlActive) != 0;
  }
  if (f.dlc >= 8) {
    i.tx_error_count = f.data[6];
    i.rx_error_count = f.data[7];
  }
  return i;
}

BusState next_bus_state(BusState cur, const ErrorFrameInfo& i) {
  if (i.bus_off) return BusState::kBusOff;
  if (i.restarted || i.back_to_active) return BusState::kErrorActive;
  if (i.passive) return BusState::kErrorPassive;
  if (i.warning) return BusState::kErrorWarning;
  return cur;
}

CanFrame make_error_frame(BusState s) {
  CanFrame f;
  f.error = true;
  f.dlc = 8;
  switch (s) {
    case BusState::kBusOff: f.id = kCanErrBusOff; break;
    case BusState::kErrorActive:
      f.id = kCanErrRestarted | kCanErrCrtl;
      f.data[1] = kCanErrCrtlActive;
      break;
    case BusState::kErrorPassive:
      f.id = kCanErrCrtl;
      f.data[1] = kCanErrCrtlRxPassive | kCanErrCrtlTxPassive;
      f.data[6] = f.data[7] = 128;
      break;
    case BusState::kErrorWarning:
      f.id = kCanErrCrtl;
      f.data[1] = kCanErrCrtlRxWarning | kCanErrCrtlTxWarning;
      f.data[6] = f.data[7] = 96;
      break;
  }
  return f;
}

std::string to_string(const CanFrame& f) {
  char buf[64];
  int n = 0;
  if (f.error) {
    n = std::snprintf(buf, sizeof buf, "ERR %03X", static_cast<unsigned>(f.id));
  } else if (f.extended) {
    n = std::snprintf(buf, sizeof buf, "%08X", static_cast<unsigned>(f.id));
  } else {
    n = std::snprintf(buf, sizeof buf, "%03X", static_cast<unsigned>(f.id));
  }
  std::string s(buf, static_cast<std::size_t>(n));
  if (f.rtr) return s + " [" + std::to_string(f.dlc) + "] remote request";
  s += " [" + std::to_string(f.dlc) + "]";
  for (std::size_t i = 0; i < f.dlc && i < 8; ++i) {
    std::snprintf(buf, sizeof buf, " %02X", f.data[i]);
    s += buf;
  }
  return s;
}

}  // namespace att::drivers::canopen
