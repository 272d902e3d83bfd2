#include "config/bind/gaze.hpp"

namespace att::config {

void read(Reader& r, core::gaze::GazeParams& p) {
  {
    Reader w = r.child("weights", "weights of the importance criteria (paper III-C)");
    p.w_angle = w.get_double("angle", p.w_angle, 0.0, 100.0, "", "low angular distance from the current view");
    p.w_communication = w.get_double("communication", p.w_communication, 0.0, 100.0, "",
                                     "proximity to the close-range communication region");
    p.w_verification = w.get_double("verification", p.w_verification, 0.0, 100.0, "",
                                    "verified persons below the target number of verifications");
    p.w_unviewed = w.get_double("unviewed", p.w_unviewed, 0.0, 100.0, "", "at least one view on every track");
    p.w_discount = w.get_double("discount", p.w_discount, 0.0, 100.0, "",
                                "discount of tracks viewed often without verification");
    w.finish();
  }
  p.target_verifications = r.get_int("target_verifications", p.target_verifications, 0, 1000, "",
                                     "verified persons are re-verified up to this count");
  p.discount_views = r.get_int("discount_views", p.discount_views, 0, 1000, "",
                               "views without verification until the discount is full");
  p.comm_center_x_m = r.get_double("comm_center_x_m", p.comm_center_x_m, -5.0, 5.0, "m",
                                   "communication region centre, x in base");
  p.comm_center_y_m = r.get_double("comm_center_y_m", p.comm_center_y_m, -5.0, 5.0, "m",
                                   "communication region centre, y in base");
  p.comm_radius_m = r.get_double("comm_radius_m", p.comm_radius_m, 0.0, 5.0, "m", "communication region radius");
  p.comm_falloff_m = r.get_double("comm_falloff_m", p.comm_falloff_m, 0.01, 20.0, "m",
                                  "communication score falls by 1/e per this distance outside the region");
  p.max_range_m = r.get_double("max_range_m", p.max_range_m, 0.1, 50.0, "m", "tracks farther away are ignored");
  p.dwell_s = r.get_double("dwell_s", p.dwell_s, 0.0, 60.0, "s", "time on a selected track before re-deciding");
  p.default_head_height_m = r.get_double("default_head_height_m", p.default_head_height_m, 0.3, 2.5, "m",
                                         "tilt target while a track's face height is unknown");
  p.torso_share = r.get_double("torso_share", p.torso_share, 0.0, 1.0, "",
                               "fraction of the horizontal gaze angle taken by the torso yaw");
  p.tof_hfov_rad = r.get_double("tof_hfov_rad", p.tof_hfov_rad, 0.1, 3.0, "rad", "ToF horizontal field of view");
  p.tof_vfov_rad = r.get_double("tof_vfov_rad", p.tof_vfov_rad, 0.1, 3.0, "rad", "ToF vertical field of view");
  p.fov_margin_rad = r.get_double("fov_margin_rad", p.fov_margin_rad, 0.0, 1.0, "rad",
                                  "gesture mode keeps its points this far inside the ToF field of view");
  p.velocity_scale = r.get_double("velocity_scale", p.velocity_scale, 0.01, 1.0, "",
                                  "fraction of each joint's maximum velocity to command");
}

}  // namespace att::config
