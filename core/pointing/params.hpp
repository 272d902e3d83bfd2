#pragma once
// Parameters of the pointing-gesture pipeline (paper Sec. V). Every threshold the paper
// gives has the paper's value as its default; the others are our choices, documented in
// docs/pointing.md. Units are in the names (SI, radians inside the code).
#include <string>

namespace att::core::pointing {

struct HeadParams {
  // Viola-Jones on the amplitude image (paper V-1).
  double upsample = 2.5;            ///< amplitude image scale before the cascades (SR4000 faces are ~18 px at 2 m)
  /// Not in the paper: the scale is raised (up to 4) so that a face at max_range_m is at
  /// least this many pixels wide after upsampling (the frontal cascade's window is 24 px):
  /// an SR4000 face at 3.5-4 m is 9-10 px, which x2.5 does not bring into the cascades'
  /// range. 0 = the fixed `upsample` (default: with 24 the faces at 3.5-4 m were found, but
  /// no gesture there, and the paper protocol's eye-hand perception error rose from 2.8 to
  /// 3.3 deg; docs/eval/pointing.md).
  int min_face_px_at_max_range = 0;
  /// Not in the paper: while no head is tracked, every other face search runs the cascades
  /// at the scale that makes a face at max_range_m this many pixels wide (up to x4; SR4000:
  /// x3.07 for 24 px), the others at `upsample` (or min_face_px_at_max_range). A head
  /// that is found at the first search keeps the paper's scale (the paper protocol is
  /// unchanged); an SR4000 face at 3.5-4 m (9-10 px) is found at the second. The search
  /// cost per run rises by ~(3.07 / 2.5)^2 on every other search only. 0 = off.
  int far_face_px_at_max_range = 24;
  /// Not in the paper: while no head is tracked, the cascades run on every this-many-th
  /// frame only (one run costs ~100x a tracked frame); 1 = every frame.
  int search_every_frames = 3;
  double cascade_scale_factor = 1.1;
  int cascade_min_neighbours = 3;
  bool use_profile = true;          ///< also the profile cascade, on the image and its mirror
  double face_width_min_m = 0.10;   ///< face box width in metres (box px * depth / f), plausibility
  double face_width_max_m = 0.35;
  double outlier_distance_m = 0.15; ///< reject face-box points farther than this from the centroid (V-1)
  int min_points = 12;              ///< 3D points needed for a head centroid
  // 3D tracking of the head cluster (V-1: "tracking the head cluster in the 3D point cloud").
  double track_radius_m = 0.14;     ///< points within this of the prediction form the head cluster
  double track_max_jump_m = 0.25;   ///< larger moves between frames = lost
  int track_iterations = 3;
  int max_lost_frames = 3;          ///< frames without a head cluster before face detection runs again
  double min_range_m = 0.5;
  double max_range_m = 4.5;
  /// Not in the paper: a face / tracked head centroid must lie this high above the floor
  /// (when the camera pose gives the floor): people 1.45-2.0 m tall standing, or seated.
  /// (Not a config key yet: docs/config.md is generated from the schema.)
  /// Rejects false faces on the torso of a tall person whose face is above the image.
  double min_face_height_m = 1.0;
  double max_face_height_m = 2.3;
  /// Not in the paper: the centroid of the visible head surface lies about half a head
  /// radius in front of the head's centre (towards the camera). The ray origin (and r) use
  /// the centroid moved by this much along the viewing ray; 0 = the paper's centroid.
  double centre_depth_offset_m = 0.05;
  /// Not in the paper: a head is implausible (dropped, face detection runs again) when more
  /// than this share of the body grown from it lies over 0.25 m above it: the head is the
  /// top of the upper body (an arm raised over the head is ~7 % of it at any distance: ~0.3 x
  /// 0.08 m of ~0.35 m^2). Guards against a tracked "head"
  /// on the torso (seen with a tall person whose face left the image). 1 = no check.
  double max_body_share_above = 0.12;
};

struct BodyParams {
  // Jump-edge filter (Fuchs & May): a pixel is a jump edge if the segment to a neighbour
  // is within this angle of the viewing ray.
  double jump_edge_angle_rad = 0.1745;  ///< 10 deg
  double jump_edge_min_step_m = 0.03;   ///< shorter segments never count (plus the noise term)
  int depth_median_px = 3;              ///< median filter of the depth before everything (0 = off)
  /// Not in the paper: pixels whose amplitude x range^2 (relative to the frame's
  /// amplitude_max) is below this are invalid (make_cloud): a reflectivity threshold that
  /// does not depend on the distance. 0 = only the sensor's own threshold.
  double min_amplitude_at_1m = 0.05;
  /// Depth noise sd at 1 m (grows with z^2), after the median filter; the region-growing
  /// step and the jump-edge minimum step grow by 3 sd(z). SR4000 datasheet ~5 mm at 1 m.
  double depth_noise_sd_at_1m_m = 0.004;
  // Region growing over the 8-neighbourhood with a 3D distance criterion (V-2).
  double grow_max_step_m = 0.06;        ///< max 3D distance between neighbouring pixels
  /// Not in the paper: the growth also steps over one invalid pixel (to the 5x5 ring, step
  /// criterion doubled) when the pixel in between has no depth. The simulated arm meets
  /// the torso only at the shoulder, and between them at 2-3 m lie a few pixels without
  /// depth (mixed with a background out of range or too dark); the arm was then never
  /// grown. false = the paper's 8-neighbourhood only.
  bool grow_bridge_invalid = false;
  /// Not in the paper: after the growth, body pixels in the shoulder zone (up to
  /// shoulder_bridge_below_head_m below the head) reach across the image up to this 3D
  /// distance (the pixels in between of any kind: without depth, background, jump edges)
  /// to valid pixels not grown yet, and the growth goes on from there. An arm whose
  /// junction with the torso is lost (a narrow chest under broad shoulders, mixed pixels
  /// or no depth at the shoulder) is otherwise never part of the body: the simulator's
  /// slim persons (girth < 0.95) hold their raised arms 2-4 cm beside the chest. 0 = off.
  double shoulder_bridge_m = 0.08;
  double shoulder_bridge_below_head_m = 0.40;
  /// Not in the paper: through pixels without depth the shoulder bridge reaches up to
  /// this far (in the image, at the source's depth; through pixels with depth still
  /// shoulder_bridge_m), and its 3D reach is the image path walked: the upper arm of dark
  /// clothing at 3-4 m loses its pixels to the amplitude threshold, leaving the forearm
  /// 7-12 cm from the shoulder with nothing in between; the depth noise (NoiseModel) is
  /// added in quadrature to the 3D reach. <= shoulder_bridge_m = off (default: 0.20 gave
  /// no gain on development seed 3, docs/eval/pointing.md section 6).
  double shoulder_bridge_no_depth_m = 0;
  double below_head_m = 1.00;           ///< paper V-2: box extends 100 cm below the head
  double horizontal_m = 1.00;           ///< paper V-2: and 100 cm in each horizontal direction
  double above_head_m = 0.50;           ///< not in the paper: room for a hand raised above the head
  // Abdomen (V-2).
  double abdomen_centre_below_head_m = 0.50;  ///< paper: abdomen centre 50 cm below the head
  double abdomen_min_below_head_m = 0.40;     ///< paper: abdomen = points >= 40 cm below the head
  double abdomen_slab_m = 0.10;               ///< slab around the centre in which the diameter is measured
  double abdomen_margin_m = 0.04;             ///< added to the measured half width before excluding
  double torso_front_margin_m = 0.10;         ///< points farther than this in front of the torso surface are arm points
  double head_exclusion_m = 0.15;             ///< points this close to the head are not arm points
  /// ...unless they are this much nearer to the camera than the head centroid (a hand or
  /// forearm in front of the face; not in the paper).
  double head_front_margin_m = 0.07;
  int min_arm_points = 15;
  // Hand and elbow (V-3).
  double hand_cost_band_m = 0.04;   ///< hand = centroid of points within this of the maximum cost
  double elbow_band_m = 0.03;       ///< elbow = centroid of points within this of the median cost
  double min_arm_length_m = 0.25;   ///< geodesic cost span of a usable arm (shoulder to tip)
  /// Not in the paper: arm components are joined when the region-growing path from one
  /// component's entry pixel back towards the head reaches another within this much path
  /// (an arm touching the torso is cut by the torso labels; about one arm thickness plus
  /// the torso margin). 0 = no joining.
  double arm_join_gap_m = 0.15;
  /// Not in the paper: an arm's hand must lie at least this far (straight line) from its
  /// shoulder point (the arm point nearest to the head). Rejects shoulder tops, whose geodesic
  /// span (from the growth path) can pass min_arm_length_m while their
  /// phi is noise (measured: <= 0.05 m); an arm raised beside the head measured 0.19 m.
  double min_arm_extent_m = 0.12;
  /// Elbow from the anatomy (not the paper's median cost, which fails when the upper arm
  /// is hidden in the torso's projection): the point on the region-growing path back from
  /// the hand at this fraction of the body height from the hand (forearm + half the hand,
  /// Drillis & Contini: 0.146 H + 0.054 H). 0 = the paper's median-cost elbow.
  double elbow_from_hand_height_ratio = 0.20;
};

struct PhaseParams {
  int velocity_window_frames = 3;   ///< hand speed over this many frames (noise)
  /// Not in the paper: the HMM features r and v use the per-axis median of the hand over
  /// the last this-many frames with an arm (HandFilter), up to hand_median_ref_range_m
  /// from the camera; beyond, the window grows with the depth noise (range^2; odd, <= 15).
  /// Beyond ~2.5 m the hand estimate jitters by 4-9 cm from frame to frame with single
  /// jumps of up to 1 m (depth noise, the maximum-cost end flipping between pieces), so
  /// the raw speed of a still hand was 0.4-0.8 m/s and the HMM, whose still hold has
  /// v ~0.07 m/s, never decoded a hold. 1 = the raw hand (the paper). The rays and the
  /// hand-at-rest check still use the raw hands.
  int hand_median_frames = 3;
  double hand_median_ref_range_m = 2.2;  ///< 0 = hand_median_frames at every range
  int min_hold_frames = 4;          ///< consecutive hold frames before a gesture is reported
  double hold_posterior_min = 0.5;  ///< hold if the posterior of the hold states exceeds this
  /// Not in the paper: up to this many frames without the hold posterior inside a hold run
  /// neither count nor end it (the posterior flickers at the phase boundaries).
  int hold_gap_frames = 3;
  /// Not in the paper: after a reported gesture the hold must have ended for more than
  /// this many frames before another gesture is reported (one gesture per hold phase; the
  /// simulated and the paper's persons rest >= 0.5 s between gestures). 0.33 s at 30 Hz.
  int rearm_frames = 10;
  /// Not in the paper: the rays are averaged over the last min_hold_frames frames of the
  /// hold run, and only once the hand has come to rest there: every hand of the window
  /// within this distance of the window's mean hand. The HMM's hold posterior often rises
  /// while the arm is still arriving (the arm pieces change from frame to frame, the hand
  /// jumps), and a mean over those frames is a ray through no arm at all. A hold run
  /// without such a window reports no gesture. 0 = the paper's behaviour (report at the
  /// min_hold_frames-th hold frame, averaged from the start of the run).
  double hold_max_hand_spread_m = 0.08;
  /// Not in the paper: beyond hand_median_ref_range_m from the camera the spread allowed
  /// grows like the depth noise, with (range / hand_median_ref_range_m)^2 (the farthest
  /// hand of the window; 3.5 m: x2.5). At 3-4 m the hand centroid of a still arm scatters
  /// by more than 8 cm from frame to frame and the hold is decoded but not reported.
  /// Off by default: on development seed 3 it gave 161 -> 165 of 192 gestures but the same
  /// 146 with the right target (the gestures it adds point elsewhere), eye-hand perception
  /// 6.0 -> 6.3 deg (docs/eval/pointing.md, section 6). (Not a config key: docs/config.md
  /// is generated from the schema.)
  bool hold_spread_with_range = false;
  /// Not in the paper: frames whose hand touches the image border (the arm leaves the
  /// field of view: the "hand" is where the image ends) do not enter the rays; the HMM
  /// still sees them. Off by default: measured, a clipped arm still gives the eye-hand
  /// direction (the arm lies on the eye-fingertip line) and rejecting it cost a quarter
  /// of the gestures with worse means (docs/eval/pointing.md).
  bool reject_hand_at_border = false;
  /// Not in the paper: frames whose hand is no free end of the arm (Arm::hand_cut) do not
  /// enter the rays; the HMM still sees them. false = they count.
  bool reject_cut_hand = true;
};

struct TargetParams {
  double max_distance_m = 1.0;      ///< best target farther from the ray = "no target" (not in the paper)
  bool use_eye_hand = true;         ///< primary ray for the target (paper VI-A: eye-hand is better)
};

struct PointingParams {
  HeadParams head;
  BodyParams body;
  PhaseParams phase;
  TargetParams target;
};

}  // namespace att::core::pointing
