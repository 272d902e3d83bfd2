#pragma once
// Joints stage: the actuator thread. Each period it sends the newest gaze command to
// the joint bus and reads the joint states (through the generic driver loop: counters,
// health, fault events); at exit it tells the drives to hold where they are.
//
// Reads:  the gaze command (LatestBox<JointCommand>).
// Writes: the joint history (camera pose at image time), one LatestBox<JointStates>
//         per reader, the output stream's joints.
// Live parameters: the driver loop's (DriverParams). Thread: "joints" (SCHED_FIFO, 10 ms).
#include <vector>

#include "daemon/stages/driver.hpp"
#include "hal/device.hpp"
#include "hal/geometry.hpp"

namespace att::daemon {

class JointsStage {
 public:
  struct Edges {
    hal::JointBus& bus;
    DriverSlot& slot;
    LatestBox<hal::JointCommand>& command;
    hal::JointHistory& history;                          ///< writes
    std::vector<LatestBox<hal::JointStates>*> states;    ///< writes, one per reader
    StateOut<hal::JointStates>* states_out = nullptr;    ///< the output stream's
  };
  JointsStage(Edges edges, const DriverParams& params, std::chrono::milliseconds period)
      : e_(std::move(edges)), params_(params), period_(period) {}

  void run(const std::atomic<bool>& stop, LoopStats& ls) {
    hal::JointStates js{};
    hal::JointCommand cmd{};
    bool have_cmd = false;
    driver_loop<hal::JointStates>(
        e_.slot, params_, stop, ls,
        [&](hal::JointStates& s, hal::Duration) {
          if (e_.command.update()) {
            cmd = e_.command.read();
            have_cmd = true;
          }
          if (have_cmd) e_.bus.command(cmd);
          return e_.bus.read(s, period_);
        },
        [&]() -> hal::JointStates& { return js; },
        [&](hal::JointStates& s) {
          e_.history.push(s);
          for (auto* b : e_.states) b->write(s);
          if (e_.states_out) e_.states_out->publish(s);
        },
        /*stale_by_period=*/false);
    // leaving: the actuators hold where they are
    hal::JointCommand hold{};
    hold.header.stamp = hal::Clock::now();
    hold.hold = true;
    e_.bus.command(hold);
  }

 private:
  Edges e_;
  const DriverParams& params_;
  std::chrono::milliseconds period_;
};

}  // namespace att::daemon
