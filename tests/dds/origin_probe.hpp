#pragma once
// A sink for the DDS integration tests (ros2_peer_test, ros2_backends_test) that remembers
// the daemon's time origin (the sim world's t = 0) for the ground truth; it drains the
// events it is given and does nothing else.
#include <atomic>
#include <chrono>
#include <cstdint>

#include "daemon/sinks/sink.hpp"

namespace att::testing {

class OriginProbe : public daemon::Sink {
 public:
  explicit OriginProbe(std::atomic<std::int64_t>& origin) : origin_(origin) {}
  const char* name() const override { return "record"; }
  daemon::Topics consumes() const override { return daemon::topics({daemon::Topic::kEvents}); }
  void attach(daemon::SinkPort& port, const daemon::SinkContext& ctx) override {
    port_ = &port;
    origin_ = ctx.origin.time_since_epoch().count();
  }
  void run(const std::atomic<bool>& stop, daemon::LoopStats& ls) override {
    while (!stop.load()) {
      ls.beat(hal::Clock::now());
      port_->bell().wait(std::chrono::milliseconds(100));
      port_->drain_events([](const daemon::Event&) {});
    }
  }

 private:
  std::atomic<std::int64_t>& origin_;
  daemon::SinkPort* port_ = nullptr;
};

}  // namespace att::testing
