#include "config/bind/showing.hpp"

namespace att::config {

void read(Reader& r, core::showing::SegmentParams& p) {
  p.max_distance_m = r.get_double("max_distance_m", p.max_distance_m, 0.3, 10.0, "m",
                                  "clusters farther from the ToF camera are neglected (paper IV-1: 2 m)");
  p.min_object_size_m = r.get_double("min_object_size_m", p.min_object_size_m, 0.0, 2.0, "m",
                                     "smallest largest-extent of an object's oriented box (paper IV-1)");
  p.max_object_size_m = r.get_double("max_object_size_m", p.max_object_size_m, 0.01, 3.0, "m",
                                     "largest largest-extent of an object's oriented box (paper IV-1)");
  if (p.max_object_size_m <= p.min_object_size_m) r.fail("max_object_size_m", "must be > min_object_size_m");
  p.edge_threshold_m = r.get_double("edge_threshold_m", p.edge_threshold_m, 0.001, 1.0, "m",
                                    "depth step that separates segments, constant part");
  p.edge_threshold_per_m = r.get_double("edge_threshold_per_m", p.edge_threshold_per_m, 0.0, 1.0, "m/m",
                                        "depth step that separates segments, growth per metre of depth");
  p.layer_depth_m = r.get_double("layer_depth_m", p.layer_depth_m, 0.02, 2.0, "m",
                                 "a segment is cut to its front layer of this depth (object + hand)");
  p.min_cluster_pixels = r.get_int("min_cluster_pixels", p.min_cluster_pixels, 1, 100000, "px",
                                   "clusters with fewer valid pixels are noise");
  p.floor_margin_m = r.get_double("floor_margin_m", p.floor_margin_m, 0.0, 1.0, "m",
                                  "points lower than this above the floor are ignored");
  p.min_height_m = r.get_double("min_height_m", p.min_height_m, 0.0, 3.0, "m", "lowest candidate centre (odom z)");
  p.max_height_m = r.get_double("max_height_m", p.max_height_m, 0.0, 4.0, "m", "highest candidate centre (odom z)");
  if (p.max_height_m <= p.min_height_m) r.fail("max_height_m", "must be > min_height_m");
  p.min_in_front_of_head_m = r.get_double("min_in_front_of_head_m", p.min_in_front_of_head_m, -1.0, 2.0, "m",
                                          "candidate must be this much nearer than the person's head");
  p.max_lateral_from_head_m = r.get_double("max_lateral_from_head_m", p.max_lateral_from_head_m, 0.05, 5.0, "m",
                                           "candidate must be within this horizontal distance of the head");
}

void read(Reader& r, core::showing::TrackParams& p) {
  p.gate_m = r.get_double("gate_m", p.gate_m, 0.01, 2.0, "m", "association gate of the candidate track");
  p.accel_sd_m_s2 = r.get_double("accel_sd_m_s2", p.accel_sd_m_s2, 0.01, 100.0, "m/s^2",
                                 "Kalman process noise (white acceleration)");
  p.measurement_sd_m = r.get_double("measurement_sd_m", p.measurement_sd_m, 0.0001, 1.0, "m",
                                    "cluster centre measurement noise");
  p.lost_after_s = r.get_double("lost_after_s", p.lost_after_s, 0.0, 10.0, "s",
                                "candidate track dropped after this long without a cluster");
  p.max_hold_speed_m_s = r.get_double("max_hold_speed_m_s", p.max_hold_speed_m_s, 0.0, 5.0, "m/s",
                                      "held still: least-squares velocity over the hold window below this");
  p.hold_time_s = r.get_double("hold_time_s", p.hold_time_s, 0.0, 10.0, "s",
                               "held still this long (window length) before a showing gesture is reported");
  p.hold_radius_m = r.get_double("hold_radius_m", p.hold_radius_m, 0.0, 1.0, "m",
                                 "held still: hold_fraction of the window's centres within this of their median");
  p.hold_fraction = r.get_double("hold_fraction", p.hold_fraction, 0.0, 1.0, "1",
                                 "held still: fraction of the window's centres within hold_radius_m");
  p.rearm_distance_m = r.get_double("rearm_distance_m", p.rearm_distance_m, 0.0, 5.0, "m",
                                    "after a report, the object must move this far before the next");
}

void read(Reader& r, core::showing::RecogniseParams& p) {
  p.hue_bins = r.get_int("hue_bins", p.hue_bins, 2, 180, "", "colour histogram hue bins (database is built with these)");
  p.saturation_bins = r.get_int("saturation_bins", p.saturation_bins, 2, 256, "", "colour histogram saturation bins");
  p.roi_margin_m = r.get_double("roi_margin_m", p.roi_margin_m, 0.0, 0.5, "m",
                                "the object's projected outline is grown by this");
  p.mask_depth_m = r.get_double("mask_depth_m", p.mask_depth_m, 0.005, 1.0, "m",
                                "colour mask: cluster points within this depth of the object's front (not the forearm)");
  p.ratio_test = r.get_double("ratio_test", p.ratio_test, 0.1, 1.0, "", "Lowe's ratio test for SIFT matches");
  p.ransac_reprojection_px = r.get_double("ransac_reprojection_px", p.ransac_reprojection_px, 0.5, 50.0, "px",
                                          "homography RANSAC inlier threshold");
  p.min_inliers = r.get_int("min_inliers", p.min_inliers, 4, 1000, "", "homography inliers needed to accept");
  p.inlier_margin = r.get_double("inlier_margin", p.inlier_margin, 1.0, 10.0, "",
                                 "best object's inliers must be this multiple of the second best's");
  p.min_histogram_similarity = r.get_double("min_histogram_similarity", p.min_histogram_similarity, 0.0, 1.0, "",
                                            "1 - Bhattacharyya distance needed to accept");
  p.accept_score = r.get_double("accept_score", p.accept_score, 0.0, 1.0, "", "combined score needed to accept");
  p.histogram_weight = r.get_double("histogram_weight", p.histogram_weight, 0.0, 1.0, "",
                                    "weight of the histogram in the combined score");
  p.inlier_saturation = r.get_double("inlier_saturation", p.inlier_saturation, 0.1, 1000.0, "",
                                     "feature score = inliers / (inliers + this)");
  p.max_query_features = r.get_int("max_query_features", p.max_query_features, 10, 10000, "",
                                   "SIFT features extracted from the object's region");
  p.min_view_area_ratio = r.get_double("min_view_area_ratio", p.min_view_area_ratio, 0.0, 100.0, "",
                                       "plausible homography: reference outline area / region mask area, minimum");
  p.max_view_area_ratio = r.get_double("max_view_area_ratio", p.max_view_area_ratio, 0.0, 100.0, "",
                                       "plausible homography: reference outline area / region mask area, maximum");
  p.max_feature_candidates = r.get_int("max_feature_candidates", p.max_feature_candidates, 1, 1000, "",
                                       "objects (best by histogram) whose features are matched");
  p.attempts = r.get_int("attempts", p.attempts, 1, 100, "", "colour frames tried before reporting unknown");
}

void read(Reader& r, core::showing::ShowingParams& p) {
  Reader s = r.child("segment", "range-image segmentation and candidate selection (paper IV-1)");
  read(s, p.segment);
  s.finish();
  Reader t = r.child("track", "candidate tracking and hold detection");
  read(t, p.track);
  t.finish();
  Reader g = r.child("recognise", "object recognition: colour histograms + SIFT (paper IV-2)");
  read(g, p.recognise);
  g.finish();
}

void read(Reader& r, ShowingConfig& c) {
  c.database_path = r.get_string("database", c.database_path,
                                 "object database (attention-train objects --out), path relative to the working directory");
  read(r, c.params);
}

}  // namespace att::config
