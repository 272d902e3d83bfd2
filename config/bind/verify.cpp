#include "config/bind/verify.hpp"

namespace att::config {

void read(Reader& r, core::verify::VerifierParams& p) {
  p.frontal_cascade = r.get_string("frontal_cascade", p.frontal_cascade, "OpenCV frontal-face cascade file");
  p.profile_cascade = r.get_string("profile_cascade", p.profile_cascade,
                                   "OpenCV profile-face cascade file (run on the image and its mirror); empty = off");
  p.upper_body_cascade = r.get_string("upper_body_cascade", p.upper_body_cascade,
                                      "OpenCV upper-body cascade (upper_body_detector: haar)");
  p.upper_body_detector = r.get_string("upper_body_detector", p.upper_body_detector,
                                       "upper-body detector on the track's patch", {"haar", "hog", "none"});
  p.face_search = r.get_string("face_search", p.face_search,
                               "where faces are searched: per-track patches or the whole frame", {"patches", "frame"});
  p.scale_factor = r.get_double("scale_factor", p.scale_factor, 1.01, 2.0, "", "cascade pyramid step");
  p.min_neighbors = r.get_int("min_neighbors", p.min_neighbors, 0, 50, "", "frontal cascade detection grouping");
  p.min_cascade_face_px = r.get_int("min_cascade_face_px", p.min_cascade_face_px, 8, 200, "px",
                                    "smallest face of the whole-frame search (face_search: frame)");
  p.max_upsample = r.get_double("max_upsample", p.max_upsample, 1.0, 8.0, "", "largest region upsampling factor");
  p.profile_only_without_frontal = r.get_bool("profile_only_without_frontal", p.profile_only_without_frontal,
                                              "skip the profile cascades in a region where a frontal face was found");
  p.split_passes = r.get_bool("split_passes", p.split_passes,
                              "patch search: one cascade pass per search of a track (frontal, profile, mirrored "
                              "profile at successive searches)");
  p.profile_every = r.get_int("profile_every", p.profile_every, 1, 20, "",
                              "split_passes: frontal passes before each profile pass");
  p.alternate_scale_phase = r.get_bool("alternate_scale_phase", p.alternate_scale_phase,
                                       "every other pass over a region shifts the cascade scales by half a step");
  p.split_band_halves = r.get_bool("split_band_halves", p.split_band_halves,
                                   "split_passes, face height unknown: frontal passes alternate between the upper and "
                                   "the lower half of the head band");
  p.head_width_m = r.get_double("head_width_m", p.head_width_m, 0.05, 0.5, "m", "width of a standard head (III-B)");
  p.face_box_multiple = r.get_double("face_box_multiple", p.face_box_multiple, 0.1, 20.0, "",
                                     "track projection must lie within this multiple of the face box width (III-B)");
  r.get_interval({"face_ratio_min", p.face_ratio_min, 0.05, 10.0,
                  "lower bound of face box width / projected head width (III-B)"},
                 {"face_ratio_max", p.face_ratio_max, 0.05, 10.0,
                  "upper bound of face box width / projected head width (III-B)"},
                 "");
  p.max_line_of_sight_m = r.get_double("max_line_of_sight_m", p.max_line_of_sight_m, 0.01, 5.0, "m",
                                       "faces farther than this from every track's position are unmatched");
  p.body_radius_m = r.get_double("body_radius_m", p.body_radius_m, 0.0, 2.0, "m",
                                 "a track nearer than the matched one, this close to the face's line of sight and "
                                 "taller than the ray there, occludes it: the face is matched to it; 0 = off");
  p.patch_width_m = r.get_double("patch_width_m", p.patch_width_m, 0.1, 5.0, "m",
                                 "upper-body rectangle width, orthogonal to the line of sight (III-B)");
  p.patch_bottom_m = r.get_double("patch_bottom_m", p.patch_bottom_m, 0.0, 3.0, "m", "height of the rectangle's bottom");
  p.patch_height_m = r.get_double("patch_height_m", p.patch_height_m, 0.1, 3.0, "m",
                                  "upper-body rectangle height (III-B: 1 m)");
  p.upper_body_width_m = r.get_double("upper_body_width_m", p.upper_body_width_m, 0.1, 2.0, "m",
                                      "expected upper-body detection width");
  r.get_interval({"upper_body_ratio_min", p.upper_body_ratio_min, 0.05, 10.0,
                  "lower bound of upper-body box width / expected width"},
                 {"upper_body_ratio_max", p.upper_body_ratio_max, 0.05, 10.0,
                  "upper bound of upper-body box width / expected width"},
                 "");
  p.hog_hit_threshold = r.get_double("hog_hit_threshold", p.hog_hit_threshold, -5.0, 5.0, "", "HOG SVM margin");
  p.min_range_m = r.get_double("min_range_m", p.min_range_m, 0.0, 20.0, "m", "tracks nearer are not examined");
  p.max_range_m = r.get_double("max_range_m", p.max_range_m, 0.1, 50.0, "m", "tracks farther are not examined");
  r.get_interval({"face_search_ratio_min", p.face_search_ratio_min, 0.05, 10.0,
                  "patch search: smallest face box searched / projected head width"},
                 {"face_search_ratio_max", p.face_search_ratio_max, 0.05, 10.0,
                  "patch search: largest frontal face box searched / projected head width"},
                 "");
  p.patch_scale_factor = r.get_double("patch_scale_factor", p.patch_scale_factor, 1.01, 2.0, "",
                                      "cascade pyramid step on the head bands (patch search)");
  p.patch_face_px = r.get_double("patch_face_px", p.patch_face_px, 8.0, 200.0, "px",
                                 "head bands are rescaled so that the smallest searched face has this width");
  p.profile_face_px = r.get_double("profile_face_px", p.profile_face_px, 8.0, 200.0, "px",
                                   "the same for the profile passes");
  p.profile_scale_factor = r.get_double("profile_scale_factor", p.profile_scale_factor, 1.01, 2.0, "",
                                        "cascade pyramid step of the profile passes (patch search)");
  r.get_interval({"profile_search_ratio_min", p.profile_search_ratio_min, 0.05, 10.0,
                  "patch search: smallest profile face box searched / projected head width"},
                 {"profile_search_ratio_max", p.profile_search_ratio_max, 0.05, 10.0,
                  "patch search: largest profile face box searched / projected head width"},
                 "");
  p.profile_min_neighbors = r.get_int("profile_min_neighbors", p.profile_min_neighbors, 0, 50, "",
                                      "profile cascade detection grouping");
  r.get_interval({"face_z_min_m", p.face_z_min_m, 0.0, 3.0,
                  "lowest face centre searched when the track's face height is unknown"},
                 {"face_z_max_m", p.face_z_max_m, 0.0, 3.0,
                  "highest face centre searched when the track's face height is unknown"},
                 "m");
  p.face_z_known_tol_m = r.get_double("face_z_known_tol_m", p.face_z_known_tol_m, 0.01, 2.0, "m",
                                      "band searched around a track's known face height (+-)");
  p.face_z_margin_m = r.get_double("face_z_margin_m", p.face_z_margin_m, 0.0, 2.0, "m",
                                   "faces whose height at the matched track lies this far outside face_z_min_m.."
                                   "face_z_max_m are rejected");
  p.reverify_interval_s = r.get_double("reverify_interval_s", p.reverify_interval_s, 0.0, 60.0, "s",
                                       "tracks verified this recently (image stamps) are not searched; 0 = always");
  p.max_tracks_per_frame = r.get_int("max_tracks_per_frame", p.max_tracks_per_frame, 0, 1000, "",
                                     "tracks searched per frame (never searched first, then least recently); 0 = all");
}

}  // namespace att::config
