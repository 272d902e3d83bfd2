#include "config/bind/people.hpp"

namespace att::config {

void read(Reader& r, core::people::LegDetectorParams& p) {
  p.segment_jump_m = r.get_double("segment_jump_m", p.segment_jump_m, 0.01, 1.0, "m",
                                  "split the low scan where consecutive points are farther apart");
  p.min_points = r.get_int("min_points", p.min_points, 1, 1000, "", "segments with fewer points are not legs");
  p.max_width_m = r.get_double("max_width_m", p.max_width_m, 0.05, 5.0, "m", "segments wider than this are not legs");
  p.max_range_m = r.get_double("max_range_m", p.max_range_m, 0.5, 100.0, "m", "ignore beams farther than this");
  p.confidence_threshold = r.get_double("confidence_threshold", p.confidence_threshold, 0.0, 1.0, "",
                                        "minimum random-forest vote fraction for a leg");
  p.position_sigma_m = r.get_double("position_sigma_m", p.position_sigma_m, 0.001, 2.0, "m",
                                    "position standard deviation reported with each leg");
}

void read(Reader& r, core::people::TorsoDetectorParams& p) {
  p.segment_jump_m = r.get_double("segment_jump_m", p.segment_jump_m, 0.01, 1.0, "m",
                                  "split the torso scan where consecutive points are farther apart");
  p.min_points = r.get_int("min_points", p.min_points, 5, 1000, "", "segments with fewer points are not torsos");
  r.get_interval({"min_width_m", p.min_width_m, 0.05, 2.0, "narrowest torso segment"},
                 {"max_width_m", p.max_width_m, 0.05, 3.0, "widest torso segment"}, "m");
  p.max_range_m = r.get_double("max_range_m", p.max_range_m, 0.5, 100.0, "m", "ignore beams farther than this");
  p.min_line_rms_m = r.get_double("min_line_rms_m", p.min_line_rms_m, 0.0, 0.5, "m",
                                  "segments straighter than this (line-fit RMS) are walls");
  p.min_corner_rms_m = r.get_double("min_corner_rms_m", p.min_corner_rms_m, 0.0, 0.5, "m",
                                    "segments fitting two lines better than this are corners");
  p.max_circle_rms_m = r.get_double("max_circle_rms_m", p.max_circle_rms_m, 0.001, 0.5, "m",
                                    "largest circle-fit RMS of a torso");
  r.get_interval({"min_radius_m", p.min_radius_m, 0.01, 2.0, "smallest fitted torso radius"},
                 {"max_radius_m", p.max_radius_m, 0.01, 5.0, "largest fitted torso radius"}, "m");
  p.centre_offset_m = r.get_double("centre_offset_m", p.centre_offset_m, 0.0, 0.5, "m",
                                   "visible surface to body centre, along the beam");
  p.position_sigma_m = r.get_double("position_sigma_m", p.position_sigma_m, 0.001, 2.0, "m",
                                    "position standard deviation reported with each torso");
}

void read(Reader& r, PeopleDetectionParams& p) {
  p.leg_model = r.get_string("leg_model", p.leg_model, "leg classifier (OpenCV RTrees, from `attention-train legs`)");
  Reader legs = r.child("legs", "leg detector in the low laser scan");
  read(legs, p.legs);
  legs.finish();
  Reader torso = r.child("torso", "torso detector in the upper laser scan");
  read(torso, p.torso);
  torso.finish();
}

}  // namespace att::config
