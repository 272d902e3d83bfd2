#pragma once
// Gesture stage: the pointing and showing pipelines on the ToF camera (with the newest
// colour image for object recognition), the gesture events, and the gesture focus for
// the gaze (paper III-C, issue 6). ToF frames are processed only while a track is worth
// gestures (worth_gestures()); otherwise they are released unread.
//
// Reads:  ToF queue, colour queue (both skip-to-latest), tracks, odometry, the joint
//         history (ToF pose at frame time), targets (Mailbox, from `targets set`),
//         a rebuilt showing pipeline (Mailbox, from `set showing.*` / SIGHUP),
//         live parameters (pointing.target.max_distance_m: LatestBox<GestureParams>).
// Writes: pointing / showing events, the gesture focus (gaze).
// Thread: "gesture" (SCHED_FIFO, event driven); step() is the loop body.
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "core/pointing/pointing_pipeline.hpp"
#include "core/showing/showing_pipeline.hpp"
#include "daemon/output.hpp"
#include "daemon/queue.hpp"
#include "daemon/settings.hpp"
#include "daemon/stages/edges.hpp"
#include "daemon/threads.hpp"
#include "hal/geometry.hpp"

namespace att::daemon {

/// ToF frames are processed only while a track is this close (the robot approaches its
/// partner before gestures, paper Sec. I; the ToF range is 5 m) and is a person or
/// likely one: verified, or a candidate that has lived kGestureMinAge and is still
/// detected in a quarter of the scans. The idle daemon must not run face detection on
/// empty rooms, nor on the short-lived candidates a chair back or a door frame
/// sometimes starts (they die within tracking.max_coast_candidate_s = 1 s).
bool worth_gestures(const core::people::Track& t);

struct GestureParams {
  double pointing_max_target_m = 1.0;  ///< target matching of each pointing ray
};

class GestureStage {
 public:
  /// Focus is kept this long after the last frame that saw the gesture (brief losses
  /// of the arm or the object must not swing the head away).
  static constexpr auto kFocusHold = std::chrono::milliseconds(1000);

  struct Edges {
    Doorbell& wake;                                   ///< rung by the ToF queue
    SampleQueue<hal::TofFrame>* tof = nullptr;        ///< nullptr: no ToF camera
    SampleQueue<hal::ColourImage>* colour = nullptr;  ///< nullptr: no colour camera
    LatestBox<core::people::Tracks>& tracks;
    LatestBox<hal::Odometry>& odometry;
    const hal::JointHistory& joints;
    Mailbox<std::vector<Target>>& targets;
    Mailbox<std::unique_ptr<core::showing::ShowingPipeline>>& showing;
    EventOut& events;              ///< writes
    LatestBox<GestureFocus>& focus;  ///< writes
  };
  using Params = LatestBox<GestureParams>;
  struct Config {
    hal::RobotGeometry geometry;
    bool use_eye_hand = true;            ///< pointing.target.use_eye_hand (not live)
    double default_head_height_m = 1.6;  ///< gaze.default_head_height_m (read once)
    std::size_t max_image_pixels = 0;    ///< colour buffer reserved at construction
    std::vector<Target> targets;         ///< initial targets
    std::string debug_dir;               ///< --debug-dir: a PNG per gesture event ("" = off)
  };
  struct Stats {
    std::atomic<std::uint64_t> frames{0};          ///< ToF frames processed
    std::atomic<std::uint64_t> showing_swaps{0};   ///< rebuilt showing pipelines swapped in
    std::atomic<std::uint64_t> focus_frames{0};    ///< frames that set the gesture focus
  };

  /// pointing / showing may be null (that gesture off).
  GestureStage(Edges edges, Params& params, Config config, std::unique_ptr<core::pointing::PointingPipeline> pointing,
               std::unique_ptr<core::showing::ShowingPipeline> showing);

  void run(const std::atomic<bool>& stop, LoopStats& ls);
  void step(hal::Time now);
  const Stats& stats() const { return stats_; }

 private:
  void process(hal::TofFrame& f, hal::Time now);
  std::string debug_path(const char* kind, hal::Time stamp, std::uint32_t person) const;

  Edges e_;
  Params& params_;
  Config c_;
  std::unique_ptr<core::pointing::PointingPipeline> pointing_;
  std::unique_ptr<core::showing::ShowingPipeline> showing_;
  std::unique_ptr<core::showing::ShowingPipeline> next_showing_;
  std::vector<Target> tg_;
  std::vector<core::pointing::Target> ptg_;
  hal::ColourImage colour_latest_;
  bool have_colour_ = false;
  GestureFocus focus_;
  hal::Time last_debug_{};
  Stats stats_;
};

}  // namespace att::daemon
