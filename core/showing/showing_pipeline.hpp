#pragma once
// Showing-gesture recognition (paper Section IV), one call per ToF frame.
//
//   ShowingPipeline pipe(params, "config/objects/objects.yml.gz");
//   // gesture thread, per ToF frame (+ the latest colour image, may be null):
//   if (auto g = pipe.process(tof, colour_or_null, odom_T_tof_optical,
//                             tof_optical_T_colour_optical, person_head_odom)) {
//     publish(*g);               // the daemon adds the person's track id
//   }
//   gaze.set_gesture_points(pipe.gaze_points());   // empty when no gesture is going on
//   cv::Mat dbg = pipe.debug_view();               // on request: PNG via cv::imwrite
//
// Steps per frame:
//  1. Segmenter: depth segments -> front layers -> 3D clusters with PCA boxes; size,
//     distance (<= 2 m), height and "in front of the person" filters; the closest
//     remaining cluster is the candidate (paper IV-1).
//  2. HoldTracker: Kalman filter on the candidate's centre (odom); a hold is the filtered
//     speed below max_hold_speed_m_s for hold_time_s.
//  3. When the hold is reached: the candidate's points on the object (within
//     mask_depth_m of its front, not the forearm behind it) are projected into the
//     colour image (intrinsics from the ColourImage, extrinsics from the caller), and
//     the Recogniser matches the masked region against the object database (paper
//     IV-2), with the camera's elevation for upright cylinder labels.
//     If the object comes out unknown, up to `attempts` further colour frames of the
//     same hold are tried; the gesture is then reported once (best attempt).
//
// Frames: tof_optical / colour_optical are camera optical frames (z forward, x right,
// y down). A_T_B maps points from frame B to frame A: odom_T_tof_optical maps ToF
// points into odom; tof_optical_T_colour_optical maps colour-optical points into the
// ToF optical frame (its inverse projects ToF points into the colour camera).
// person_head_odom: the head (face) of the person the robot is attending to, if known;
// with it, the candidate must be in front of that person (see SegmentParams).
//
// Time: the ToF frame's header.stamp (no clocks). Threading: not thread-safe; one
// pipeline per gesture thread. process() does not allocate in steady state except inside
// OpenCV when recognition runs (once per gesture). Throws std::runtime_error from the
// constructor if the database cannot be loaded.
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/showing/hold_tracker.hpp"
#include "core/showing/params.hpp"
#include "core/showing/recogniser.hpp"
#include "core/showing/segmentation.hpp"
#include "hal/types.hpp"

namespace att::core::showing {

/// A recognised showing gesture.
struct ShowingGesture {
  hal::Time stamp{};          ///< ToF frame on which it was reported
  std::string object;         ///< database name, or "unknown"
  std::string best_guess;     ///< best-scoring database object (also when unknown)
  double score = 0;           ///< best guess's combined score, 0..1
  bool known = false;
  int inliers = 0;            ///< homography inliers of the best guess
  double histogram_similarity = 0;
  Eigen::Vector3d position_odom_m = Eigen::Vector3d::Zero();  ///< object box centre
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();           ///< box extents, largest first
  double held_s = 0;          ///< time held still when reported
  double tracked_s = 0;       ///< time since the candidate was first tracked
  bool had_colour = false;    ///< false: no colour image, object necessarily unknown
};

class ShowingPipeline {
 public:
  /// Loads the object database (ObjectDatabase::load). Throws std::runtime_error.
  ShowingPipeline(ShowingParams p, const std::string& database_path);
  /// With a database in memory (tests, eval).
  ShowingPipeline(ShowingParams p, ObjectDatabase db);
  ~ShowingPipeline();

  std::optional<ShowingGesture> process(const hal::TofFrame& tof, const hal::ColourImage* colour_or_null,
                                        const Eigen::Isometry3d& odom_T_tof_optical,
                                        const Eigen::Isometry3d& tof_optical_T_colour_optical,
                                        std::optional<Eigen::Vector3d> person_head_odom);

  /// Points (odom) the gaze should keep in the ToF camera's view while a gesture is
  /// going on: the person's face (if given) and the held object. Empty otherwise.
  const std::vector<Eigen::Vector3d>& gaze_points() const { return gaze_points_; }
  /// True while a candidate is tracked in front of the person.
  bool gesture_in_progress() const { return tracker_.tracking(); }
  /// True if the next process() call may run the recogniser (a recognition is pending,
  /// or the hold time is about to be reached): callers that decode or render colour
  /// images on demand pass one then (others simply always pass the latest).
  bool wants_colour() const {
    return pending_ || (tracker_.holding() && tracker_.held_s() + 0.1 >= p_.track.hold_time_s);
  }

  /// Debug view of the last frame (BGR): left the depth image with the clusters (grey)
  /// and the candidate (green), middle the colour image with the outline of the
  /// object's mask and, after recognition, the inlier feature matches and the result
  /// text, right the region the recogniser saw, enlarged, outside its mask darkened.
  cv::Mat debug_view() const;

  const Segmenter& segmenter() const { return seg_; }
  const HoldTracker& tracker() const { return tracker_; }
  const Recogniser& recogniser() const { return rec_; }
  /// The last candidate cluster (ToF optical frame), if any.
  const std::optional<Cluster>& last_candidate() const { return last_candidate_; }
  /// The last recognition result (of the last gesture).
  const std::optional<Recognition>& last_recognition() const { return last_recognition_; }
  /// The recogniser's result on the last colour frame it ran on, and how many times it ran.
  const std::optional<Recognition>& last_attempt() const { return last_attempt_; }
  int recognitions_run() const { return recognitions_run_; }
  /// Clears tracking state (e.g. when the attended person changes).
  void reset();

  /// Projects a candidate into the colour image: region of interest and mask (255 on
  /// the object). Returns false if it is not (sufficiently) in the image.
  bool project(const Cluster& c, const hal::ColourImage& colour, const Eigen::Isometry3d& tof_T_colour,
               cv::Rect& roi, cv::Mat& mask) const;

 private:
  ShowingParams p_;
  Segmenter seg_;
  HoldTracker tracker_;
  Recogniser rec_;
  std::vector<Eigen::Vector3d> gaze_points_;
  std::optional<Cluster> last_candidate_;
  std::optional<Recognition> last_recognition_;
  std::optional<Recognition> last_attempt_;
  int recognitions_run_ = 0;
  // Pending recognition of the current hold.
  int attempts_ = 0;
  bool pending_ = false;
  std::optional<ShowingGesture> best_attempt_;
  // Debug state.
  struct Debug;
  std::unique_ptr<Debug> dbg_;
};

}  // namespace att::core::showing
