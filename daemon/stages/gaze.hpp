#pragma once
// Gaze stage: the GazeScheduler (paper III-C) with the command socket's look_at
// overrides and the gesture thread's focus -> the head's joint command.
//
// Reads:  tracks, odometry, joint states, gesture focus, look_at requests (server),
//         live parameters (gaze.*: LatestBox<GazeParams>).
// Writes: the joint command (joints stage), the track just viewed (tracker).
// Thread: "gaze" (SCHED_FIFO, periodic daemon.gaze_period_ms); step() is the loop body.
#include <atomic>
#include <chrono>
#include <optional>

#include "core/gaze/gaze_scheduler.hpp"
#include "daemon/queue.hpp"
#include "daemon/stages/edges.hpp"
#include "daemon/threads.hpp"
#include "hal/types.hpp"

namespace att::daemon {

class GazeStage {
 public:
  struct Edges {
    LatestBox<core::people::Tracks>& tracks;
    LatestBox<hal::Odometry>& odometry;
    LatestBox<hal::JointStates>& joints;
    LatestBox<GestureFocus>& focus;
    EventRing<LookAt>& look_at;
    LatestBox<hal::JointCommand>& command;  ///< writes
    LatestBox<std::uint32_t>& viewed;       ///< writes
  };
  /// The live parameters (gaze.* except the ToF fields of view), set between steps.
  using Params = LatestBox<core::gaze::GazeParams>;
  struct Stats {
    std::atomic<std::uint64_t> gesture_steps{0};  ///< steps in gesture-focus mode
  };

  GazeStage(Edges edges, Params& params, core::gaze::GazeScheduler scheduler, std::chrono::milliseconds period);

  void run(const std::atomic<bool>& stop, LoopStats& ls);
  /// One decision at `now`: applies new parameters and look_at requests, then the
  /// gesture focus (odom points re-expressed in the current base frame), then the
  /// scheduler; publishes the command stamped `now`.
  core::gaze::GazeDecision step(hal::Time now);
  const Stats& stats() const { return stats_; }

 private:
  Edges e_;
  Params& params_;
  core::gaze::GazeScheduler gaze_;
  std::chrono::milliseconds period_;
  bool focus_on_ = false;
  Stats stats_;
};

}  // namespace att::daemon
