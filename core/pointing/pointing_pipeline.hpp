#pragma once
// Pointing-gesture recognition from one ToF camera (paper Sec. V), per frame:
//   1. head: Viola-Jones faces in the amplitude image, head centroid from the face
//      box's 3D points, then the head cluster tracked in 3D (HeadTracker);
//   2. body: jump-edge filter, region growing from the head within the upper-body box
//      (100 cm down, 100 cm to each side), abdomen diameter, arm segments (BodySegmenter);
//   3. hand = centroid of the max-geodesic-cost arm points, elbow = median-cost point,
//      shoulder = arm point nearest the head;
//   4. phases: features (r, phi, v) through the composed HMM (PhaseHmm); a hold phase of
//      PhaseParams::min_hold_frames frames triggers one gesture;
//   5. rays: eye-hand (head centroid -> hand) and elbow-hand, averaged over the hold
//      frames, in the odometry frame, matched to the targets (set_targets, odom frame).
//
// Usage (gesture thread):
//   PointingPipeline pp(params, "config/models/pointing_hmm.yaml",
//                       {"/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml",
//                        "/usr/share/opencv4/haarcascades/haarcascade_profileface.xml"});
//   pp.set_targets(targets_odom);
//   for each ToF frame: if (auto g = pp.process(frame, odom_T_optical)) { g->track_id = ...; publish(*g); }
//
// Contracts:
//  - process(): frame is a hal::TofFrame (depth = optical z, 0/NaN invalid);
//    odom_T_optical maps optical-frame points of THIS frame into the odometry frame
//    (z up); the caller interpolates the head joints to the frame's stamp. Returns a
//    gesture exactly once per detected hold phase (at the frame that confirms it).
//  - Single-threaded, no clocks, no I/O (except the constructor loading the model and
//    cascades, and write_debug_png() on explicit request). No allocation per frame after
//    the first frames at a given image size, except when a gesture is returned (strings).
//  - Errors: the constructor throws std::runtime_error naming the file if the model or
//    a cascade cannot be loaded. process() never throws on bad data; it returns nullopt.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/pointing/body.hpp"
#include "core/pointing/gesture.hpp"
#include "core/pointing/head.hpp"
#include "core/pointing/hmm.hpp"
#include "core/pointing/params.hpp"
#include "core/pointing/types.hpp"
#include "hal/types.hpp"

namespace att::core::pointing {

struct CascadePaths {
  std::string frontal;  ///< "" = no frontal cascade
  std::string profile;  ///< "" = no profile cascade (mirrored profile uses the same file)
};

/// Default OpenCV cascade files of this system (Debian's opencv-data).
CascadePaths default_cascades();

/// What the last process() call saw (debugging, evaluation, tests). Optical frame of
/// that frame unless stated.
struct FrameResult {
  hal::Time stamp{};
  HeadState head;
  bool body_ok = false;
  bool arm_ok = false;
  Arm arm;                     ///< the pointing arm (valid if arm_ok)
  Features features;
  Phase phase = Phase::kRest;  ///< decoded phase
  std::array<double, kPhaseCount> phase_posterior{};
  Eigen::Isometry3d odom_T_optical = Eigen::Isometry3d::Identity();
  // In odom (valid if arm_ok): the per-frame rays (the gesture averages over the hold).
  Ray eye_hand_odom, elbow_hand_odom;
  ArmObservation observation;  ///< what went into the GestureDetector (odom)
};

class PointingPipeline {
 public:
  /// model_path: HMM model file from `attention-train pointing` ("" = built-in default
  /// model). cascades: see CascadePaths.
  PointingPipeline(PointingParams params, const std::string& model_path, const CascadePaths& cascades);
  /// Use an in-memory model (evaluation, tests).
  PointingPipeline(PointingParams params, PhaseHmm model, const CascadePaths& cascades);

  std::optional<PointingGesture> process(const hal::TofFrame& frame, const Eigen::Isometry3d& odom_T_optical);

  /// Targets in the odometry frame (replaces the previous set).
  void set_targets(std::vector<Target> targets) { targets_ = std::move(targets); }
  const std::vector<Target>& targets() const { return targets_; }

  /// Optional hint: attend to the person whose head is near this point (odom frame),
  /// e.g. from the laser tracker; nullopt = nearest face. Used when a face detection
  /// chooses between several faces.
  void set_attended_head(std::optional<Eigen::Vector3d> head_odom) { attended_head_ = head_odom; }
  /// Start head tracking at a known point (odom), skipping the face detector.
  void seed_head(const Eigen::Vector3d& head_odom, const Eigen::Isometry3d& odom_T_optical);
  /// Forget the head track and the phase state.
  void reset();

  // Intermediate results of the last frame.
  const FrameResult& last() const { return last_; }
  const HeadState& head() const { return head_.state(); }
  const BodyResult& body() const { return body_; }
  const Cloud& cloud() const { return cloud_; }
  const PhaseHmm& model() const { return det_.model(); }
  const PointingParams& params() const { return p_; }
  long face_detector_runs() const { return head_.detector_runs(); }

  /// Debug view like the paper's Fig. 3 (BGR): amplitude with the face box | body,
  /// abdomen and arm segments | a 3D side view of the body points with head, shoulder,
  /// elbow, hand and both rays. Built from the last frame.
  cv::Mat debug_image() const;
  /// Writes debug_image() as PNG. Returns false if writing failed.
  bool write_debug_png(const std::string& path) const;

 private:
  void update_features(const hal::TofFrame& frame, const Eigen::Isometry3d& odom_T_optical);
  /// The head centroid moved to the head's centre (HeadParams::centre_depth_offset_m).
  Eigen::Vector3f head_centre_optical() const;

  PointingParams p_;
  GestureDetector det_;
  HeadTracker head_;
  BodySegmenter seg_;
  Cloud cloud_;
  BodyResult body_;
  FrameResult last_;
  std::vector<Target> targets_;
  std::optional<Eigen::Vector3d> attended_head_;
  std::vector<float> amp_store_;   // last amplitude image (debug view)
  hal::Intrinsics intr_;

  // hand (odom) behind the features r and v, and the frames without an arm since the last
  HandFilter hand_filter_;
  int no_arm_frames_ = 0;
};

}  // namespace att::core::pointing
