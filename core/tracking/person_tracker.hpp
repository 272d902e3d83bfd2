#pragma once
// Multi-hypothesis person tracker (paper Sec. III-A).
//
// One constant-velocity Kalman filter per hypothesis on [x y vx vy] in the ODOMETRY
// frame. The robot's own motion is compensated by giving the tracker the base pose in
// odom for every scan: detections (base frame) are transformed base->odom, so a
// static person stays static in the filter while the robot drives or turns.
//
// Per scan (update()):
//   1. predict every track to t (constant velocity, white-acceleration process noise);
//   2. torso detections: Hungarian assignment (one torso per track), Mahalanobis gate;
//   3. leg detections: several legs per track (both legs of a person), each leg goes to
//      the gated track with the smallest Mahalanobis distance; the track is corrected
//      with the mean of its legs (a leg is offset from the body centre: extra noise);
//   4. new tracks: from unassociated torso detections (two-laser mode, the paper). In
//      single-laser mode (no torso laser, as on most robots and in the real bags) new
//      tracks start from unassociated legs through "seeds": a pair of legs close
//      together, or one persistent leg, seen in N of the last M scans. Standing people
//      keep producing leg detections, so they get and keep a track;
//   5. spurious tracks (low detection rate, long coasting, exploded covariance) are
//      removed; duplicates (two tracks on one person) are merged.
// Tracks start as candidates and become verified through on_verified() (vision).
//
// Units: metres, seconds. Thread safety: none (one owner thread). Real-time: update()
// does not allocate once its buffers have grown to the scene size (no I/O, no clocks).
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/people/detection.hpp"
#include "core/people/track.hpp"
#include "core/tracking/hungarian.hpp"
#include "hal/time.hpp"
#include "hal/types.hpp"

namespace att::core::tracking {

struct TrackerParams {
  // --- Kalman filter (paper III-A gives the model, not the numbers) ---
  double accel_noise_m_s2 = 1.5;        ///< sd of white acceleration (process noise)
  double init_velocity_sd_m_s = 1.0;    ///< initial velocity uncertainty of a new track
  double max_speed_m_s = 2.5;           ///< velocity is clamped to this (walking people)
  double leg_offset_sd_m = 0.12;        ///< one leg vs the body centre (added noise)
  double leg_pair_offset_sd_m = 0.05;   ///< midpoint of two legs vs the body centre
  double torso_noise_sd_m = 0.05;       ///< added to the torso detection covariance
  // --- data association ---
  double gate_chi2 = 9.21;              ///< Mahalanobis^2 gate (chi^2, 2 dof, 99 %)
  double max_gate_m = 0.8;              ///< hard Euclidean cap on any association
  double min_leg_confidence = 0.3;      ///< legs below are ignored entirely
  // --- track creation ---
  bool single_laser = false;            ///< legs-only mode: create tracks from legs
  bool auto_single_laser = true;        ///< also use leg seeds while no torso was ever seen
  double seed_pair_max_distance_m = 0.55;  ///< two legs closer than this form a pair seed
  double seed_gate_m = 0.35;            ///< a seed re-finds its leg(s) within this radius
  int seed_window_scans = 8;            ///< M of "N in M"
  int seed_pair_hits = 3;               ///< N for pair seeds (two legs moving together)
  int seed_single_hits = 6;             ///< N for a single persistent leg
  /// Mean leg confidence a seed needs to be promoted. 0.3 = the leg detector's own
  /// threshold: on real scans most detections of a present person score 0.3-0.5, and
  /// with 0.5 (until issue 16) their seeds never became tracks (docs/eval/tracking.md).
  double seed_min_confidence = 0.3;
  /// Time-window rule, independent of the scan rate: a seed hit in at least
  /// seed_window_min_hits scans and in seed_window_hit_fraction of the scans of the last
  /// seed_window_s becomes a track (at 7.5-10 Hz: 3 of the last 4-5 scans, a walker seen
  /// in most scans is reported within 0.4-0.6 s; the scan-count rules above needed 6 of
  /// 8). 0 = off.
  double seed_window_s = 0.5;
  double seed_window_hit_fraction = 0.6;
  int seed_window_min_hits = 3;
  /// ... of which at least this many saw two legs (a pair, or one two-leg segment).
  int seed_window_min_pair_hits = 1;
  /// Mean leg confidence a seed that was never seen as two legs (no pair, no two-leg
  /// segment) needs to be promoted by any rule: on negative_2, two of the five false
  /// tracks were lone-leg seeds with mean confidence 0.36 and 0.46 and 6 hits; the
  /// lone-leg seeds promoted on the annotated bags scored 0.52-0.60.
  /// <= seed_min_confidence = off.
  double seed_single_min_confidence = 0.5;
  /// If > 0, seed_single_min_confidence holds only until a lone-leg seed has this many
  /// hits; then seed_min_confidence applies again. 8 (1.1 s at 7.5 Hz, 0.2 s at 40 Hz)
  /// gives the simulated crowd (40 Hz, walkers often seen by one leg) back its MOTA
  /// (0.593 -> 0.601 over six seeds, HEAD before the rule 0.603) but the real 10 Hz
  /// demo_stationary recording its false positives (104 -> 150); 0 = always
  /// (docs/eval/tracking.md).
  int seed_single_strict_max_hits = 0;
  double new_track_clearance_m = 0.45;  ///< no new track this close to an existing one
  // --- track removal ---
  double detection_rate_alpha = 0.1;    ///< EMA weight of the newest scan in detection_rate
  double min_detection_rate = 0.25;     ///< below this (after grace) a track is spurious
  double removal_grace_s = 1.0;         ///< detection-rate test starts after this age
  double max_coast_candidate_s = 1.0;   ///< candidates without detection die after this
  double max_coast_verified_s = 3.0;    ///< verified persons are kept longer (occlusions)
  double max_position_sd_m = 1.0;       ///< sqrt of the largest position eigenvalue
  double merge_distance_m = 0.3;        ///< two tracks this close: the younger is dropped
  // --- legs-only additions (low-recall, high-precision leg detector; issue 4) ---
  /// Velocity of a track that was not detected in the previous scan decays with this time
  /// constant (zero-velocity prior while coasting: a person who stops is not carried
  /// away by the last walking velocity). 0 = off (pure constant velocity). Only while
  /// tracks start from legs (single-laser mode): with a torso laser, gaps are occlusions
  /// of walking people and constant velocity measured better (demo MOTA 0.86 vs 0.77).
  double coast_velocity_tau_s = 1.0;
  /// Seeds also accumulate evidence over time: every hit adds the leg confidence (a pair
  /// twice), the sum decays with this time constant; a seed with at least
  /// seed_min_evidence and seed_min_hits hits becomes a track (in addition to N-in-M).
  double seed_evidence_tau_s = 1.0;
  double seed_min_evidence = 3.0;       ///< 0 = evidence rule off
  int seed_min_hits = 4;                ///< scans with a hit a seed needs for the evidence rule
  double seed_speed_m_s = 1.5;          ///< seed gate grows by this x time since its last hit
  /// Detection-rate floor while new tracks come from legs (single-laser mode): a leg
  /// detector with low recall re-detects a standing person in only a few scans (at 40 Hz
  /// the per-scan EMA falls below 0.03 after a 0.75 s gap; 0.01 takes 1.1 s, beyond
  /// max_coast_candidate_s, so in legs-only mode the coast limit decides).
  double min_detection_rate_legs = 0.01;
  // --- free-space / occupancy evidence from the leg scan (set_leg_scan(); optional) ---
  bool use_scan_evidence = true;        ///< use the scan given with set_leg_scan() (legs-only mode only)
  double evidence_radius_m = 0.3;       ///< scan points this close to a track support it
  double evidence_ring_m = 0.6;         ///< isolation test: beams on both sides must pass behind within this
  double evidence_min_width_m = 0.08;   ///< supporting points must span this (thinner: furniture legs)
  double free_space_remove_s = 0.6;     ///< a track seen through (free space) this long is removed
  double max_coast_supported_candidate_s = 8.0;  ///< coast limit of a candidate still supported by scan points
  double max_coast_supported_verified_s = 30.0;  ///< same for verified persons
  double support_sd_m = 0.15;           ///< noise of the supporting points' mean as a measurement
};

/// Transforms detections from a scan frame into the base frame (2D: uses the mount's
/// yaw and xy; roll/pitch of a laser are assumed 0). base_T_laser = RobotGeometry::
/// laser_low.transform() (or laser_high).
people::Detections to_base(const people::Detections& in_laser, const Eigen::Isometry3d& base_T_laser);
void to_base(const people::Detections& in_laser, const Eigen::Isometry3d& base_T_laser,
             people::Detections& out_base);

class PersonTracker {
 public:
  explicit PersonTracker(TrackerParams params = {});

  /// One scan (or one synchronised pair of scans). t must not decrease (older scans are
  /// ignored and counted). odom_T_base: base pose in the odometry frame at t.
  /// legs_base / torsos_base: detections in the BASE frame (see to_base()).
  /// torsos_base empty = no torso laser / nothing seen.
  void update(hal::Time t, const Eigen::Isometry3d& odom_T_base, const people::Detections& legs_base,
              const people::Detections& torsos_base);

  /// Optional: the leg (low) laser scan the leg detections of the NEXT update() came
  /// from, with the laser's mount (base_T_laser). update() then uses it for free-space
  /// and occupancy evidence at undetected tracks: a track whose place the laser sees
  /// through is removed after free_space_remove_s; a track with unclassified scan points
  /// at its place (an isolated object, not a wall) is kept up to max_coast_supported_*
  /// and corrected weakly towards them (a standing person whose legs the classifier
  /// misses). The pointer is used by the next update() only, then forgotten.
  void set_leg_scan(const hal::LaserScan* scan, const Eigen::Isometry3d& base_T_laser);

  /// Current hypotheses, in odom and base (the latest odom_T_base) with covariance.
  people::Tracks tracks() const;
  void tracks(people::Tracks& out) const;  ///< non-allocating variant (reuses out)
  std::size_t size() const { return tracks_.size(); }

  /// Vision confirmed track `id` (a face or an upper body) at t. face_height_m > 0 sets
  /// the face height (z of the face in base/odom, metres); 0 keeps the previous value.
  /// Returns false if the id is unknown.
  bool on_verified(std::uint32_t id, hal::Time t, double face_height_m);
  /// The gaze looked at track `id` (one visit). Returns false if the id is unknown.
  bool on_viewed(std::uint32_t id);

  const TrackerParams& params() const { return p_; }
  std::uint64_t stale_updates() const { return stale_updates_; }
  std::size_t seeds() const { return seeds_.size(); }

 private:
  struct Hyp {
    people::Track track;
    Eigen::Vector4d x;
    Eigen::Matrix4d P;
    double leg_sum_x = 0, leg_sum_y = 0;
    int legs = 0;
    double leg_cov = 0;
    bool detected = false;
    bool was_detected = false;   // in the previous scan
    hal::Time last_supported{};  // last scan with supporting scan points (set_leg_scan())
    bool ever_supported = false;
    bool was_supported = false;  // supported by scan points in the previous scan
    double free_s = 0;           // time seen through (free space) without a detection
  };
  enum class Evidence { kUnknown, kOccupied, kFree };
  struct SeedObs {
    Eigen::Vector2d pos = Eigen::Vector2d::Zero();
    double conf = 0;
    bool pair = false;
  };
  struct Seed {
    Eigen::Vector2d pos = Eigen::Vector2d::Zero();
    std::uint32_t hits_mask = 0;  // bit 0 = latest scan
    std::uint32_t recent_mask = 0;  // same, the last 32 scans (time-window rule)
    std::uint32_t recent_pair_mask = 0;  // scans whose hit was a pair
    int scans = 0;
    int pair_hits = 0;
    double conf_sum = 0;
    int conf_n = 0;
    bool hit = false;
    bool hit_pair = false;
    double evidence = 0;
    int total_hits = 0;
    hal::Time last_hit{};
  };

  void predict(Hyp& h, double dt) const;
  double mahalanobis2(const Hyp& h, const Eigen::Vector2d& z, const Eigen::Matrix2d& R) const;
  void correct(Hyp& h, const Eigen::Vector2d& z, const Eigen::Matrix2d& R) const;
  void create(const Eigen::Vector2d& pos_odom, const Eigen::Matrix2d& R, hal::Time t);
  bool clear_of_tracks(const Eigen::Vector2d& pos_odom) const;
  void update_seeds(hal::Time t);
  void prune(hal::Time t);
  bool seeding() const { return p_.single_laser || (p_.auto_single_laser && !torso_seen_); }
  void fill(const Hyp& h, people::Track& out) const;
  Evidence scan_evidence(const Hyp& h, Eigen::Vector2d& support_odom) const;

  TrackerParams p_;
  std::vector<Hyp> tracks_;
  std::vector<Seed> seeds_;
  std::array<hal::Time, 32> scan_times_{};  // stamps of the last 32 updates, [0] = latest
  int scan_times_n_ = 0;
  std::uint32_t next_id_ = 1;
  bool have_time_ = false;
  bool torso_seen_ = false;
  hal::Time last_t_{};
  Eigen::Isometry3d odom_T_base_ = Eigen::Isometry3d::Identity();
  std::uint64_t stale_updates_ = 0;
  double last_dt_ = 0;
  const hal::LaserScan* scan_ = nullptr;
  Eigen::Isometry3d base_T_laser_ = Eigen::Isometry3d::Identity();
  // scratch (reused between scans)
  people::Detections legs_odom_, torsos_odom_;
  std::vector<char> leg_used_, torso_used_, grouped_;
  std::vector<SeedObs> seed_obs_;
  Eigen::MatrixXd cost_;
  HungarianSolver hungarian_;
};

}  // namespace att::core::tracking
