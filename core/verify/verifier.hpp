#pragma once
// Visual verification of person tracks (paper Sec. III-B).
//
// Faces: OpenCV Viola-Jones cascades, frontal and profile (the profile cascade finds
// faces turned one way, so it also runs on the mirrored image). Each face is matched
// to the track closest to the line of sight towards it (horizontal distance of the track
// from the viewing ray) and must pass the paper's two scale checks:
//   1. the track's projection lies horizontally within face_box_multiple x the face
//      box width, centred on the box;
//   2. face box width / projected width of a standard head (head_width_m) at the track's
//      depth lies in [face_ratio_min, face_ratio_max].
// The face height is the height of the face ray where it passes the track (the track
// position projected onto the face direction in the horizontal plane).
//
// Upper bodies: run only on the patch where the track projects: a rectangle around the
// track, orthogonal to the line of sight, patch_width_m wide, spanning patch_bottom_m ..
// patch_bottom_m + patch_height_m (1 m in the paper). OpenCV ships no HOG upper-body
// model; the default is OpenCV's haarcascade_upperbody.xml (a real upper-body model that
// fits the paper's 1 m patch); "hog" runs cv::HOGDescriptor's default people detector
// (full body, 64x128) on the patch extended down to the floor. See docs/tracking.md.
//
// Faces are searched per track by default (face_search: "patches"): only in the head
// band of the track's patch (face centres between face_z_min_m and face_z_max_m, or
// around the track's known face height; no wider than check 1 can accept), rescaled so
// that the smallest face worth finding is just above the cascade's native window, with
// the cascade's min/max size from the expected head size at the track's range (a few
// pyramid levels). split_passes (default): each search of a track runs ONE cascade
// pass, in the sequence frontal, frontal, profile, frontal, frontal, mirrored profile;
// frontal passes on a track without a known face height alternate between the upper and
// lower half of the band, and every other pass shifts the scales by half a step. The
// whole frame can be searched instead ("frame"), which is what the benchmark compares.
// Matching also applies an occlusion rule (ours): a nearer track whose body the face's
// line of sight meets first (body_radius_m) takes the face, then the checks decide.
//
// Bounded cost per frame: a track this Verifier verified less than reverify_interval_s
// ago (image stamps) is not searched, and at most max_tracks_per_frame tracks are
// searched per frame, never-verified ones first, then the least recently searched.
// The upper-body detector runs only on searched tracks that no face verified.
//
// Frames: base_T_optical maps colour-camera optical-frame points (z forward, x right,
// y down) into the base frame. Tracks: position_base_m must be for the image's stamp.
// Thread safety: one Verifier per thread (cv::CascadeClassifier is not shareable).
// No I/O except loading the cascade files named in the params (constructor; throws
// std::runtime_error naming the file if one cannot be loaded).
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/people/track.hpp"
#include "hal/types.hpp"

namespace att::core::verify {

struct VerifierParams {
  std::string frontal_cascade = "/usr/share/opencv4/lbpcascades/lbpcascade_frontalface.xml";
  std::string profile_cascade = "/usr/share/opencv4/haarcascades/haarcascade_profileface.xml";  ///< "" = off
  std::string upper_body_cascade = "/usr/share/opencv4/haarcascades/haarcascade_upperbody.xml";
  std::string upper_body_detector = "none";  ///< "haar", "hog" or "none" (default: see docs/eval/verify.md)
  std::string face_search = "patches";       ///< "patches" (per-track regions) or "frame"
  double scale_factor = 1.1;                 ///< cascade pyramid step
  int min_neighbors = 2;                     ///< cascade grouping of the frontal pass
  int min_cascade_face_px = 24;              ///< smallest face of the whole-frame search
  double max_upsample = 3.0;                 ///< regions with smaller expected faces are upsampled up to this
  bool profile_only_without_frontal = true;  ///< skip the profile cascades in a region with a frontal face
                                             ///< (split_passes: false; split, the sequence always advances)
  bool split_passes = true;                  ///< patch search: one cascade pass per track search (frontal,
                                             ///< profile, mirrored profile at consecutive searches)
  int profile_every = 2;                     ///< split_passes: frontal passes before each profile pass
  bool alternate_scale_phase = true;         ///< every other frontal pass over a region shifts the scales by half a step
  bool split_band_halves = true;             ///< split_passes, face height unknown: lower / upper half of the band per pass
  // --- paper III-B scale checks (the paper gives no numbers; ours are documented) ---
  double head_width_m = 0.16;                ///< "standard sized head"
  double face_box_multiple = 2.0;            ///< track projection within this x box width
  double face_ratio_min = 0.65;              ///< face box width / projected head width
  double face_ratio_max = 1.6;
  double max_line_of_sight_m = 0.5;          ///< a face farther than this from every track is unmatched
  double body_radius_m = 0.3;                ///< a nearer track this close to a face's ray occludes the matched
                                             ///< one: the face is matched to it instead (ours); 0 = off
  // --- upper-body patch (paper III-B: 1 m tall, orthogonal to the line of sight) ---
  double patch_width_m = 1.0;                ///< covers reasonable upper-body widths
  double patch_bottom_m = 0.9;               ///< z of the rectangle's bottom edge
  double patch_height_m = 1.0;               ///< paper: 1 m
  double upper_body_width_m = 0.5;           ///< expected detection width (shoulders + margin)
  double upper_body_ratio_min = 0.5;
  double upper_body_ratio_max = 2.0;
  double hog_hit_threshold = 0.0;            ///< HOG SVM margin
  double min_range_m = 0.5;                  ///< tracks nearer / farther are not examined
  double max_range_m = 6.0;
  // --- cost bounds of the patch search (issue 4: < 5 ms per 640x480 frame) ---
  double face_search_ratio_min = 0.75;       ///< cascade size window: box width / expected head width
  double face_search_ratio_max = 1.3;        ///< (within the check-2 bounds; 6 levels at 1.1)
  double patch_scale_factor = 1.1;          ///< cascade pyramid step on the head bands
  double patch_face_px = 36;                 ///< head bands are rescaled so the smallest searched face has this width
  double profile_face_px = 32;               ///< the same for the profile passes (their smallest box searched);
                                             ///< with the 20 px window, boxes from 1.34 x head up are then on
                                             ///< levels OpenCV scans at a 1 px stride (see docs/tracking.md)
  double profile_scale_factor = 1.1;         ///< cascade pyramid step of the profile passes on the head bands
  double profile_search_ratio_min = 1.0;     ///< profile passes: box widths searched / expected head width
  double profile_search_ratio_max = 1.6;     ///< (profile boxes measured 1.3-1.6 x head; check 2 ends at 1.6)
  int profile_min_neighbors = 2;             ///< cascade grouping of the profile passes
  double face_z_min_m = 1.0;                 ///< face centre heights searched (face height unknown)
  double face_z_max_m = 1.85;
  double face_z_known_tol_m = 0.2;           ///< +- around the track's known face_height_m
  double face_z_margin_m = 0.15;             ///< faces whose height at the matched track is outside
                                             ///< [face_z_min_m, face_z_max_m] +- this are rejected
  double reverify_interval_s = 1.0;          ///< tracks verified this recently are skipped; 0 = never
  int max_tracks_per_frame = 1;              ///< tracks searched per frame; 0 = all

  /// The verifier's settings before issue 4's speed work (the "previous default" of
  /// docs/eval/verify.md, what benchmarks and tests compare with): Haar frontal cascade
  /// (min_neighbors 3), every search runs all passes (frontal, profile, mirrored profile;
  /// profile only where no frontal face) over the whole head band, box widths 0.7-1.45 x
  /// head (profile 0.7-1.6), bands rescaled for a smallest face of 32 px, steps 1.1.
  /// The other fields are the defaults.
  static VerifierParams exhaustive();
};

struct Verification {
  enum class Cue { kFrontalFace, kProfileFace, kUpperBody };
  std::uint32_t track_id = 0;
  Cue cue = Cue::kFrontalFace;
  cv::Rect box;                 ///< detection in image pixels
  double face_height_m = 0.0;   ///< base-frame z of the face (0 for upper bodies)
  double scale_ratio = 0.0;     ///< box width / expected width
};
const char* to_string(Verification::Cue c);

struct VerifierStats {
  int regions = 0;               ///< patches examined
  int faces = 0;                 ///< raw face detections (after de-duplication)
  int faces_unmatched = 0;       ///< no track near the line of sight
  int faces_rejected_position = 0;  ///< check 1 failed
  int faces_rejected_scale = 0;     ///< check 2 failed
  int faces_rejected_height = 0;    ///< face height at the matched track implausible
  int faces_rematched_occluded = 0; ///< matched to a nearer track whose body the ray meets first
  int upper_bodies = 0;
  int skipped_recent = 0;        ///< tracks not searched: verified within reverify_interval_s
  int deferred = 0;              ///< tracks not searched: over max_tracks_per_frame
  int cascade_passes = 0;        ///< detectMultiScale calls (faces and upper bodies)
  long search_pixels = 0;        ///< pixels of the (rescaled) images given to the detectors
};

/// The image rectangle in which patch search looks for the face of a track at
/// track_base_m (clipped; nullopt as project_patch). face_height_m > 0: around it.
/// max_box_ratio: largest box searched / projected head width (0: the largest of the
/// frontal and the profile search, face_search_ratio_max / profile_search_ratio_max).
/// half (face height unknown only): 0 the lower, 1 the upper half of face_z_min_m ..
/// face_z_max_m (each extended by half the largest box, as the whole band), -1 all.
std::optional<cv::Rect> face_band(const Eigen::Vector2d& track_base_m, double face_height_m,
                                  const Eigen::Isometry3d& base_T_optical, const hal::Intrinsics& K,
                                  const VerifierParams& p, double max_box_ratio = 0, int half = -1);

/// Where a track projects: the paper's rectangle (patch_width_m wide, orthogonal to the
/// line of sight, z from bottom to bottom+height) as an image rectangle clipped to the
/// image; nullopt if behind the camera, out of range or outside the image.
std::optional<cv::Rect> project_patch(const Eigen::Vector2d& track_base_m, const Eigen::Isometry3d& base_T_optical,
                                      const hal::Intrinsics& K, double width_m, double bottom_m, double height_m);

class Verifier {
 public:
  explicit Verifier(VerifierParams params = {});
  ~Verifier();
  Verifier(Verifier&&) noexcept;
  Verifier& operator=(Verifier&&) noexcept;

  /// Detects faces and upper bodies and returns one entry per verified (track, cue).
  std::vector<Verification> process(const hal::ColourImage& image, const Eigen::Isometry3d& base_T_optical,
                                     const people::Tracks& tracks);
  void process(const hal::ColourImage& image, const Eigen::Isometry3d& base_T_optical, const people::Tracks& tracks,
               std::vector<Verification>& out);

  const VerifierStats& last_stats() const { return stats_; }
  const VerifierParams& params() const { return p_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  VerifierParams p_;
  VerifierStats stats_;
};

}  // namespace att::core::verify
