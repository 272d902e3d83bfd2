#include "config/bind/pointing.hpp"

namespace att::config {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

void read(Reader& r, core::pointing::PointingParams& p) {
  {
    Reader h = r.child("head", "head detection (Viola-Jones) and 3D head tracking (paper V-1)");
    auto& q = p.head;
    q.upsample = h.get_double("upsample", q.upsample, 1.0, 4.0, "", "amplitude image scale before the face cascades");
    q.cascade_scale_factor = h.get_double("cascade_scale_factor", q.cascade_scale_factor, 1.01, 2.0, "", "cascade pyramid step");
    q.cascade_min_neighbours = h.get_int("cascade_min_neighbours", q.cascade_min_neighbours, 0, 20, "", "cascade detections needed per face");
    q.use_profile = h.get_bool("use_profile", q.use_profile, "also run the profile cascade (and on the mirrored image)");
    h.get_interval({"face_width_min_m", q.face_width_min_m, 0.01, 1.0, "smallest plausible face box width"},
                   {"face_width_max_m", q.face_width_max_m, 0.01, 1.0, "largest plausible face box width"}, "m",
                   /*strict=*/true);
    q.outlier_distance_m = h.get_double("outlier_distance_m", q.outlier_distance_m, 0.01, 1.0, "m", "face-box points farther than this from the centroid are outliers (paper V-1)");
    q.min_points = h.get_int("min_points", q.min_points, 1, 10000, "", "3D points needed for a head centroid");
    q.track_radius_m = h.get_double("track_radius_m", q.track_radius_m, 0.03, 0.5, "m", "radius of the tracked head cluster");
    q.track_max_jump_m = h.get_double("track_max_jump_m", q.track_max_jump_m, 0.01, 2.0, "m", "larger head moves between frames = lost");
    q.track_iterations = h.get_int("track_iterations", q.track_iterations, 1, 20, "", "mean-shift iterations of the head tracker");
    q.max_lost_frames = h.get_int("max_lost_frames", q.max_lost_frames, 0, 100, "frames", "frames the last head is kept when neither tracked nor detected");
    h.get_interval({"min_range_m", q.min_range_m, 0.1, 10, "nearest head considered"},
                   {"max_range_m", q.max_range_m, 0.1, 10, "farthest head considered"}, "m", /*strict=*/true);
    q.centre_depth_offset_m = h.get_double("centre_depth_offset_m", q.centre_depth_offset_m, 0.0, 0.2, "m", "ray origin = head centroid moved this far along the viewing ray (visible surface -> head centre; 0 = paper)");
    q.max_body_share_above = h.get_double("max_body_share_above", q.max_body_share_above, 0.0, 1.0, "", "head dropped when more than this share of its body lies over 0.25 m above it (1 = no check)");
    h.finish();
  }
  {
    Reader b = r.child("body", "body segmentation, abdomen, arms, hand and elbow (paper V-2, V-3)");
    auto& q = p.body;
    const double jump_deg = b.get_double("jump_edge_angle_deg", q.jump_edge_angle_rad / kDeg, 0.5, 45, "deg", "jump edge: segment to a neighbour within this angle of the viewing ray");
    q.jump_edge_angle_rad = jump_deg * kDeg;
    q.jump_edge_min_step_m = b.get_double("jump_edge_min_step_m", q.jump_edge_min_step_m, 0.0, 1.0, "m", "jump edge: shorter segments never count (plus 3 noise sd)");
    q.depth_median_px = b.get_int("depth_median_px", q.depth_median_px, 0, 5, "px", "median filter of the depth image (0 = off, 3 or 5)");
    if (q.depth_median_px != 0 && q.depth_median_px != 3 && q.depth_median_px != 5) b.fail("depth_median_px", "must be 0, 3 or 5");
    q.min_amplitude_at_1m = b.get_double("min_amplitude_at_1m", q.min_amplitude_at_1m, 0.0, 1.0, "", "pixels whose amplitude x range^2 (of amplitude_max) is below this are invalid: a reflectivity threshold at every distance (0 = only the camera's)");
    q.depth_noise_sd_at_1m_m = b.get_double("depth_noise_sd_at_1m_m", q.depth_noise_sd_at_1m_m, 0.0, 0.1, "m", "depth noise sd at 1 m after the median (grows with z^2); widens the growth step and jump-edge minimum by 3 sd");
    q.grow_bridge_invalid = b.get_bool("grow_bridge_invalid", q.grow_bridge_invalid, "region growing also steps over one pixel without depth (step doubled)");
    q.grow_max_step_m = b.get_double("grow_max_step_m", q.grow_max_step_m, 0.005, 0.5, "m", "region growing: max 3D distance between neighbouring pixels");
    q.below_head_m = b.get_double("below_head_m", q.below_head_m, 0.1, 3.0, "m", "body box extends this far below the head (paper: 1.0)");
    q.horizontal_m = b.get_double("horizontal_m", q.horizontal_m, 0.1, 3.0, "m", "body box extends this far in each horizontal direction (paper: 1.0)");
    q.above_head_m = b.get_double("above_head_m", q.above_head_m, 0.0, 2.0, "m", "body box extends this far above the head (raised hands)");
    q.abdomen_centre_below_head_m = b.get_double("abdomen_centre_below_head_m", q.abdomen_centre_below_head_m, 0.1, 1.5, "m", "abdomen centre below the head (paper: 0.5)");
    q.abdomen_min_below_head_m = b.get_double("abdomen_min_below_head_m", q.abdomen_min_below_head_m, 0.1, 1.5, "m", "abdomen points lie at least this far below the head (paper: 0.4)");
    q.abdomen_slab_m = b.get_double("abdomen_slab_m", q.abdomen_slab_m, 0.01, 0.5, "m", "height of the slab in which the abdomen diameter is measured");
    q.abdomen_margin_m = b.get_double("abdomen_margin_m", q.abdomen_margin_m, 0.0, 0.3, "m", "added to the abdomen radius before excluding points");
    q.torso_front_margin_m = b.get_double("torso_front_margin_m", q.torso_front_margin_m, 0.0, 0.5, "m", "points farther than this in front of the torso surface are arm points");
    q.head_exclusion_m = b.get_double("head_exclusion_m", q.head_exclusion_m, 0.0, 0.5, "m", "points this close to the head are not arm points");
    q.head_front_margin_m = b.get_double("head_front_margin_m", q.head_front_margin_m, 0.0, 0.5, "m", "points near the head but this much nearer to the camera than it are arm points (hand in front of the face)");
    q.elbow_from_hand_height_ratio = b.get_double("elbow_from_hand_height_ratio", q.elbow_from_hand_height_ratio, 0.0, 0.5, "", "elbow on the growth path at this fraction of the body height from the hand (0 = paper's median-cost elbow)");
    q.min_arm_points = b.get_int("min_arm_points", q.min_arm_points, 1, 100000, "", "smallest arm segment");
    q.hand_cost_band_m = b.get_double("hand_cost_band_m", q.hand_cost_band_m, 0.001, 0.5, "m", "hand = centroid of the points within this of the maximum geodesic cost");
    q.elbow_band_m = b.get_double("elbow_band_m", q.elbow_band_m, 0.001, 0.5, "m", "elbow = centroid of the points within this of the median cost");
    q.min_arm_length_m = b.get_double("min_arm_length_m", q.min_arm_length_m, 0.0, 2.0, "m", "shortest usable arm segment (geodesic)");
    q.min_arm_extent_m = b.get_double("min_arm_extent_m", q.min_arm_extent_m, 0.0, 2.0, "m", "shortest straight-line distance shoulder point -> hand of a usable arm");
    q.arm_join_gap_m = b.get_double("arm_join_gap_m", q.arm_join_gap_m, 0.0, 1.0, "m", "arm pieces joined when the growth path from one reaches another within this (0 = off)");
    b.finish();
  }
  {
    Reader h = r.child("phase", "gesture phases (HMM, paper V-4)");
    auto& q = p.phase;
    q.velocity_window_frames = h.get_int("velocity_window_frames", q.velocity_window_frames, 1, 15, "frames", "hand speed over this many frames");
    q.hand_median_frames = h.get_int("hand_median_frames", q.hand_median_frames, 1, 15, "frames", "r and v from the per-axis median of the hand over this many frames with an arm (1 = raw hand)");
    q.hand_median_ref_range_m = h.get_double("hand_median_ref_range_m", q.hand_median_ref_range_m, 0.0, 10.0, "m", "beyond this hand range the median window grows with range^2 (0 = fixed window)");
    q.min_hold_frames = h.get_int("min_hold_frames", q.min_hold_frames, 1, 300, "frames", "consecutive hold frames before a gesture is reported");
    q.hold_posterior_min = h.get_double("hold_posterior_min", q.hold_posterior_min, 0.0, 1.0, "", "hold if the hold states' posterior exceeds this");
    q.hold_gap_frames = h.get_int("hold_gap_frames", q.hold_gap_frames, 0, 100, "frames", "frames without the hold posterior that neither count nor end a hold run");
    q.rearm_frames = h.get_int("rearm_frames", q.rearm_frames, 0, 1000, "frames", "after a gesture, the hold must have ended this long before the next is reported");
    q.hold_max_hand_spread_m = h.get_double("hold_max_hand_spread_m", q.hold_max_hand_spread_m, 0.0, 0.5, "m", "rays from the last min_hold_frames hold frames once every hand there is within this of their mean (0 = from the start of the hold run)");
    q.reject_hand_at_border = h.get_bool("reject_hand_at_border", q.reject_hand_at_border, "frames whose hand touches the image border do not enter the rays");
    q.reject_cut_hand = h.get_bool("reject_cut_hand", q.reject_cut_hand, "frames whose hand is no free end of the arm (touches the torso) do not enter the rays");
    h.finish();
  }
  {
    Reader t = r.child("target", "pointing target selection (paper V-5)");
    auto& q = p.target;
    q.max_distance_m = t.get_double("max_distance_m", q.max_distance_m, 0.01, 20, "m", "best target farther than this from the ray = no target");
    q.use_eye_hand = t.get_bool("use_eye_hand", q.use_eye_hand, "primary ray: eye-hand (true, paper VI-A) or elbow-hand (false)");
    t.finish();
  }
}

}  // namespace att::config
