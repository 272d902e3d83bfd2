#pragma once
// Vision stage: face / upper-body verification of the tracks on the colour camera.
// Only tracks a laser detected within kVerifyDetectedWithin are searched: a coasting
// track (a person occluded, or a candidate a chair back started and that dies within
// max_coast_candidate_s) has no one to verify where it is.
//
// Reads:  colour queue (skip-to-latest), tracks, the joint history (camera pose at
//         image time), live parameters (verify.rate_hz: LatestBox<VisionParams>).
// Writes: verifications (tracker).
// Thread: "vision" (SCHED_OTHER, event driven); step() is the loop body.
#include <atomic>
#include <memory>
#include <vector>

#include "core/verify/verifier.hpp"
#include "daemon/queue.hpp"
#include "daemon/stages/edges.hpp"
#include "daemon/threads.hpp"
#include "hal/geometry.hpp"

namespace att::daemon {

struct VisionParams {
  double rate_hz = 0;  ///< verifier runs per second at most (0 = every colour frame)
};

class VisionStage {
 public:
  static constexpr hal::Duration kVerifyDetectedWithin = std::chrono::milliseconds(250);
  struct Edges {
    Doorbell& wake;                                  ///< rung by the colour queue
    SampleQueue<hal::ColourImage>* colour = nullptr;  ///< nullptr: no camera
    LatestBox<core::people::Tracks>& tracks;
    const hal::JointHistory& joints;
    EventRing<VerifiedTrack>& verifications;  ///< writes
  };
  using Params = LatestBox<VisionParams>;
  struct Stats {
    std::atomic<std::uint64_t> verifier_runs{0};
  };

  /// verifier may be null (verification off: the frames are released unread).
  VisionStage(Edges edges, Params& params, std::unique_ptr<core::verify::Verifier> verifier,
              const hal::RobotGeometry& geometry);

  void run(const std::atomic<bool>& stop, LoopStats& ls);
  void step(hal::Time now);
  const Stats& stats() const { return stats_; }

 private:
  Edges e_;
  Params& params_;
  std::unique_ptr<core::verify::Verifier> verifier_;
  const hal::RobotGeometry& geometry_;
  std::vector<core::verify::Verification> found_;
  core::people::Tracks seen_;  // the tracks the lasers still see (reused buffer)
  hal::Time last_run_{};
  Stats stats_;
};

}  // namespace att::daemon
