#pragma once
// Tracker stage: merges the two laser streams by timestamp (scans closer than
// kPairWindow are one update; a scan waits at most kMergeWait for the other laser),
// predicts with odometry, runs the leg and torso detectors and the PersonTracker,
// publishes the tracks and the person events (appeared / verified / lost).
//
// Reads:  laser_low, laser_high, odometry queues; verifications (vision); viewed (gaze).
// Writes: one LatestBox<Tracks> per reader, the output stream's tracks, person events.
// No live parameters. Thread: "tracker" (SCHED_FIFO); step() is the loop body.
#include <Eigen/Geometry>
#include <atomic>
#include <functional>
#include <optional>
#include <vector>

#include "core/people/leg_detector.hpp"
#include "core/people/torso_detector.hpp"
#include "core/tracking/person_tracker.hpp"
#include "daemon/output.hpp"
#include "daemon/queue.hpp"
#include "daemon/stages/edges.hpp"
#include "daemon/threads.hpp"

namespace att::daemon {

class TrackerStage {
 public:
  static constexpr auto kMergeWait = std::chrono::milliseconds(30);   ///< wait for the other laser this long
  static constexpr auto kPairWindow = std::chrono::milliseconds(15);  ///< scans closer than this are one update

  struct Edges {
    Doorbell& wake;                              ///< rung by the three queues
    SampleQueue<hal::LaserScan>* low = nullptr;  ///< nullptr: no such device
    SampleQueue<hal::LaserScan>* high = nullptr;
    SampleQueue<hal::Odometry>* odom = nullptr;
    EventRing<VerifiedTrack>& verifications;
    LatestBox<std::uint32_t>& viewed;
    std::vector<LatestBox<core::people::Tracks>*> tracks;  ///< one per reader
    StateOut<core::people::Tracks>* tracks_out = nullptr;  ///< the output stream's
    EventOut& events;
  };
  struct Algorithms {
    std::optional<core::people::LegDetector> legs;  ///< nullopt: torso laser only
    core::people::TorsoDetector torso{core::people::TorsoDetectorParams{}};
    core::tracking::PersonTracker tracker{core::tracking::TrackerParams{}};
    Eigen::Isometry3d base_T_low = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d base_T_high = Eigen::Isometry3d::Identity();
  };

  TrackerStage(Edges edges, Algorithms algorithms);

  /// The thread: waits on the doorbell, step() per wake, until stop.
  void run(const std::atomic<bool>& stop, LoopStats& ls);
  /// One pass: drains odometry, then merges and processes every scan that is ready.
  /// now() (read before each decision) says whether a lone scan has waited long enough
  /// for the other laser (compared with the queue's publish time).
  void step(const std::function<hal::Time()>& now);
  void step(hal::Time now) {
    step([now] { return now; });
  }
  /// Tracker updates so far.
  std::uint64_t updates() const { return updates_; }

 private:
  struct Known {
    std::uint32_t id;
    core::people::TrackState state;
    Eigen::Vector2d pos, vel;
    hal::Time stamp;
    bool seen;
  };
  void process(hal::LaserScan* lo, hal::LaserScan* hi);
  void publish_tracks(const core::people::Tracks& tracks, hal::Time t);

  Edges e_;
  Algorithms a_;
  hal::LaserScan* low_ = nullptr;
  hal::LaserScan* high_ = nullptr;
  hal::Time low_pub_{}, high_pub_{};
  Eigen::Isometry3d odom_T_base_ = Eigen::Isometry3d::Identity();
  core::people::Detections legs_, torsos_, legs_base_, torsos_base_;
  core::people::Tracks out_;
  std::vector<Known> known_;
  std::uint64_t updates_ = 0;
};

}  // namespace att::daemon
