#pragma once
// In-process CAN bus: any number of endpoints (each a CanTransport); a frame sent on one
// endpoint is delivered to every other endpoint whose filters accept it, never back to
// the sender (like CAN_RAW with loopback on and recv_own_msgs off).
//
// Each endpoint has a bounded receive queue; overflow policy: the NEW frame is dropped
// and counted (rx_overruns), like a CAN controller's receive overrun.
// Thread-safe: any thread may send on any endpoint; one thread receives per endpoint.
// The bus uses mutexes and condition variables: it is a simulation and test device, not
// a real-time path (the real-time path on the robot is the kernel's SocketCAN).
//
// Fault injection (any thread, takes effect on the next frame):
//   * drop_next(n): the next n frames sent (by anyone) are lost.
//   * set_drop_filter(f): frames for which f(frame) is true are lost (e.g. one node).
//   * set_bus_off(true): every endpoint goes bus-off: send() gives kBusOff, receivers
//     get an error frame (if they enabled error reporting) and bus_state() == kBusOff;
//     set_bus_off(false) restarts (error frame "restarted", state error-active).
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "drivers/canopen/can_transport.hpp"

namespace att::drivers::canopen {

class InProcBus : public std::enable_shared_from_this<InProcBus> {
 public:
  static std::shared_ptr<InProcBus> create() { return std::shared_ptr<InProcBus>(new InProcBus()); }

  /// A new endpoint attached to this bus. The endpoint keeps the bus alive.
  std::shared_ptr<CanTransport> endpoint(const std::string& name, std::size_t queue_capacity = 256);

  void drop_next(std::size_t n);
  void set_drop_filter(std::function<bool(const CanFrame&)> f);
  void set_bus_off(bool off);
  bool bus_off() const;
  std::uint64_t frames_dropped() const;

  class Endpoint;

 private:
  InProcBus() = default;
  friend class Endpoint;
  TxStatus deliver(const Endpoint* from, const CanFrame& f);
  void detach(const Endpoint* ep);

  mutable std::mutex m_;
  std::vector<Endpoint*> endpoints_;
  std::size_t drop_next_ = 0;
  std::function<bool(const CanFrame&)> drop_filter_;
  bool bus_off_ = false;
  std::uint64_t dropped_ = 0;
};

}  // namespace att::drivers::canopen
