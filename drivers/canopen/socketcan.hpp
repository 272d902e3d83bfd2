#pragma once
// SocketCAN transport: one CAN_RAW socket bound to an interface by name.
//   * CAN_RAW_FILTER for set_filters(), CAN_RAW_ERR_FILTER (all error classes) so the
//     bus state is tracked from the kernel's error frames (bus-off, passive, restarted).
//   * Receive timestamps: SO_TIMESTAMPNS (kernel receive time, CLOCK_REALTIME), mapped
//     onto hal::Clock (CLOCK_MONOTONIC) with the realtime-monotonic offset measured at
//     receive; falls back to the user-space receive time.
//   * Blocking with timeout via poll(); frames we send ourselves are not received
//     (CAN_RAW_RECV_OWN_MSGS off, the kernel default).
// Construction throws std::runtime_error naming the interface and the errno text when
// the kernel has no CAN ("Address family not supported by protocol") or the interface
// does not exist. Move-only; closes the socket on destruction.
#include <memory>
#include <mutex>
#include <string>

#include "drivers/canopen/can_transport.hpp"

namespace att::drivers::canopen {

class SocketCanTransport final : public CanTransport {
 public:
  explicit SocketCanTransport(const std::string& ifname);
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  TxStatus send(const CanFrame& frame) override;
  RxStatus receive(CanFrame& out, hal::Duration timeout) override;
  void set_filters(const std::vector<CanFilter>& filters) override;
  void set_error_reporting(bool on) override;
  BusState bus_state() const override;
  TransportCounters counters() const override;
  std::string name() const override { return "socketcan:" + ifname_; }

 private:
  std::string ifname_;
  int fd_ = -1;
  mutable std::mutex m_;  // guards state_, counters_, errors_on_
  BusState state_ = BusState::kErrorActive;
  TransportCounters counters_;
  bool errors_on_ = false;
};

/// Factory for the daemon's registry: throws std::runtime_error if ifname cannot be opened.
std::shared_ptr<CanTransport> make_socketcan(const std::string& ifname);

}  // namespace att::drivers::canopen
