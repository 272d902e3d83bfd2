#pragma once
// Head detection and tracking (paper V-1). Viola-Jones frontal and profile (and the
// mirrored profile) cascades on the amplitude image normalised to 8 bit and upsampled
// (an SR4000 face at 2 m is ~18 px, below the cascades' ~20-24 px floor); the head
// centroid from the 3D points in the face box with outliers rejected; then the head
// cluster is tracked in 3D, so the cascades only run while no head is tracked.
// Optical frame, metres. Not thread-safe; the cascades are loaded once.
#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>
#include <optional>
#include <string>

#include "core/pointing/body.hpp"
#include "core/pointing/params.hpp"

namespace att::core::pointing {

struct HeadState {
  bool valid = false;
  bool from_face = false;          ///< this frame's estimate came from a face detection
  bool stale = false;              ///< neither tracked nor detected this frame: last known position
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< optical frame
  cv::Rect face_box;               ///< in original pixels (empty when tracked)
  int points = 0;
  int frames_tracked = 0;
};

class HeadTracker {
 public:
  /// frontal / profile: OpenCV cascade XML files ("" = skip that cascade). Throws
  /// std::runtime_error if a given file cannot be loaded.
  HeadTracker(HeadParams p, const std::string& frontal_cascade, const std::string& profile_cascade);

  /// One frame. up = world up in the optical frame. If a head is tracked, it is
  /// followed in 3D; otherwise (or once lost) the face detector runs. `prefer` (optical
  /// frame), if given, picks the face nearest to it; else the nearest to the camera.
  const HeadState& update(const hal::TofFrame& f, const Cloud& c, const Eigen::Vector3f& up,
                          const std::optional<Eigen::Vector3f>& prefer = std::nullopt);
  /// World height of the optical centre above the floor (from the caller's pose; the
  /// floor is z = 0 of its frame), or nullopt if unknown. When known, faces and tracked
  /// heads whose centroid lies outside [min_face_height_m, max_face_height_m] above the
  /// floor are rejected (a "face" on the chest of a person whose real face is above the
  /// image, seen before the head turns up to it).
  void set_camera_height(std::optional<float> h_m) { cam_height_m_ = h_m; }
  /// Start tracking from a known head position (tests, or a hint from the laser tracker).
  void seed(const Eigen::Vector3f& centroid_optical);
  void reset();
  const HeadState& state() const { return state_; }
  bool has_cascades() const { return !frontal_.empty() || !profile_.empty(); }
  /// Number of face-detector runs so far (benchmarks, tests).
  long detector_runs() const { return detector_runs_; }
  /// Amplitude upsampling of the last face search (HeadParams::far_face_px_at_max_range; tests).
  double last_search_scale() const { return last_scale_; }

  /// Centroid of the face box's 3D points with outlier rejection (paper V-1). Exposed
  /// for tests. Returns false if too few points.
  bool centroid_from_box(const Cloud& c, const cv::Rect& box, Eigen::Vector3f& centroid, int& n) const;

 private:
  bool detect(const hal::TofFrame& f, const Cloud& c, const Eigen::Vector3f& up, bool far_scale,
              const std::optional<Eigen::Vector3f>& prefer);
  bool track(const Cloud& c, const hal::Intrinsics& intr, const Eigen::Vector3f& up);

  HeadParams p_;
  cv::CascadeClassifier frontal_, profile_;
  HeadState state_;
  bool plausible_height(const Eigen::Vector3f& c, const Eigen::Vector3f& up) const;

  float top_offset_m_ = 0.10f;  ///< head top above the centroid, measured at detection
  std::optional<float> cam_height_m_;
  int lost_frames_ = 0;
  int search_skip_ = 0;  ///< frames to skip before the next face search (search_every_frames)
  long detector_runs_ = 0;
  double last_scale_ = 0;
  long searches_ = 0;    ///< face searches since the last head (HeadParams::far_face_px_at_max_range alternates)
  cv::Mat amp8_, up8_, flipped_;
  std::vector<cv::Rect> faces_;
  std::vector<float> scratch_;
};

}  // namespace att::core::pointing
