#include "config/bind/tracking.hpp"

namespace att::config {

void read(Reader& r, core::tracking::TrackerParams& p) {
  p.accel_noise_m_s2 = r.get_double("accel_noise_m_s2", p.accel_noise_m_s2, 0.01, 20.0, "m/s^2",
                                    "sd of the white-acceleration process noise (constant-velocity KF)");
  p.init_velocity_sd_m_s = r.get_double("init_velocity_sd_m_s", p.init_velocity_sd_m_s, 0.01, 10.0, "m/s",
                                        "initial velocity uncertainty of a new track");
  p.max_speed_m_s = r.get_double("max_speed_m_s", p.max_speed_m_s, 0.1, 10.0, "m/s", "track velocity is clamped to this");
  p.leg_offset_sd_m = r.get_double("leg_offset_sd_m", p.leg_offset_sd_m, 0.0, 1.0, "m",
                                   "extra noise of one leg as a measurement of the body centre");
  p.leg_pair_offset_sd_m = r.get_double("leg_pair_offset_sd_m", p.leg_pair_offset_sd_m, 0.0, 1.0, "m",
                                        "extra noise of the midpoint of two legs");
  p.torso_noise_sd_m = r.get_double("torso_noise_sd_m", p.torso_noise_sd_m, 0.0, 1.0, "m",
                                    "added to the torso detection's covariance");
  p.gate_chi2 = r.get_double("gate_chi2", p.gate_chi2, 0.1, 100.0, "",
                             "Mahalanobis^2 association gate (chi^2 with 2 dof; 9.21 = 99 %)");
  p.max_gate_m = r.get_double("max_gate_m", p.max_gate_m, 0.05, 5.0, "m", "hard Euclidean cap on any association");
  p.min_leg_confidence = r.get_double("min_leg_confidence", p.min_leg_confidence, 0.0, 1.0, "",
                                      "leg detections below this confidence are ignored");
  p.single_laser = r.get_bool("single_laser", p.single_laser,
                              "legs-only mode: new tracks start from legs (no torso laser)");
  p.auto_single_laser = r.get_bool("auto_single_laser", p.auto_single_laser,
                                   "use leg seeds while no torso detection was ever received");
  p.seed_pair_max_distance_m = r.get_double("seed_pair_max_distance_m", p.seed_pair_max_distance_m, 0.05, 2.0, "m",
                                            "two free legs closer than this form a pair seed");
  p.seed_gate_m = r.get_double("seed_gate_m", p.seed_gate_m, 0.05, 2.0, "m",
                               "a seed re-finds its leg(s) within this radius in the next scan");
  p.seed_window_scans = r.get_int("seed_window_scans", p.seed_window_scans, 1, 32, "scans", "M of the N-in-M seed test");
  p.seed_pair_hits = r.get_int("seed_pair_hits", p.seed_pair_hits, 1, 32, "scans",
                               "N for pair seeds (two legs moving together)");
  p.seed_single_hits = r.get_int("seed_single_hits", p.seed_single_hits, 1, 32, "scans",
                                 "N for a single persistent leg");
  if (p.seed_pair_hits > p.seed_window_scans || p.seed_single_hits > p.seed_window_scans)
    r.fail("seed_window_scans", "must be >= seed_pair_hits and seed_single_hits");
  p.seed_min_confidence = r.get_double("seed_min_confidence", p.seed_min_confidence, 0.0, 1.0, "",
                                       "mean leg confidence a seed needs to become a track");
  p.seed_window_s = r.get_double("seed_window_s", p.seed_window_s, 0.0, 2.0, "s",
                                 "time-window seed rule: the window (0 = rule off)");
  p.seed_window_hit_fraction = r.get_double("seed_window_hit_fraction", p.seed_window_hit_fraction, 0.0, 1.0, "",
                                            "share of the window's scans a seed must be hit in");
  p.seed_window_min_hits = r.get_int("seed_window_min_hits", p.seed_window_min_hits, 1, 32, "scans",
                                     "hits in the window a seed needs at least");
  p.seed_window_min_pair_hits = r.get_int("seed_window_min_pair_hits", p.seed_window_min_pair_hits, 0, 32, "scans",
                                          "of the window's hits, at least this many saw two legs");
  p.seed_single_min_confidence =
      r.get_double("seed_single_min_confidence", p.seed_single_min_confidence, 0.0, 1.0, "",
                   "mean leg confidence a seed never seen as two legs needs");
  p.seed_single_strict_max_hits =
      r.get_int("seed_single_strict_max_hits", p.seed_single_strict_max_hits, 0, 1000, "scans",
                "if > 0, seed_single_min_confidence holds only until a lone-leg seed has this many hits");
  p.new_track_clearance_m = r.get_double("new_track_clearance_m", p.new_track_clearance_m, 0.0, 3.0, "m",
                                         "no new track closer than this to an existing one");
  p.detection_rate_alpha = r.get_double("detection_rate_alpha", p.detection_rate_alpha, 0.001, 1.0, "",
                                        "EMA weight of the newest scan in a track's detection rate");
  p.min_detection_rate = r.get_double("min_detection_rate", p.min_detection_rate, 0.0, 1.0, "",
                                      "candidate tracks below this detection rate are spurious and removed");
  p.removal_grace_s = r.get_double("removal_grace_s", p.removal_grace_s, 0.0, 60.0, "s",
                                   "the detection-rate test starts at this track age");
  p.max_coast_candidate_s = r.get_double("max_coast_candidate_s", p.max_coast_candidate_s, 0.05, 60.0, "s",
                                         "candidates without any detection are removed after this");
  p.max_coast_verified_s = r.get_double("max_coast_verified_s", p.max_coast_verified_s, 0.05, 120.0, "s",
                                        "verified persons without any detection are removed after this");
  p.max_position_sd_m = r.get_double("max_position_sd_m", p.max_position_sd_m, 0.05, 10.0, "m",
                                     "tracks whose position sd exceeds this are removed");
  p.merge_distance_m = r.get_double("merge_distance_m", p.merge_distance_m, 0.0, 2.0, "m",
                                    "two tracks closer than this are merged (the younger is dropped)");
  p.coast_velocity_tau_s = r.get_double("coast_velocity_tau_s", p.coast_velocity_tau_s, 0.0, 60.0, "s",
                                        "velocity of an undetected track decays with this time constant (0 = off)");
  p.seed_evidence_tau_s = r.get_double("seed_evidence_tau_s", p.seed_evidence_tau_s, 0.01, 60.0, "s",
                                       "time constant of the decaying evidence sum of a leg seed");
  p.seed_min_evidence = r.get_double("seed_min_evidence", p.seed_min_evidence, 0.0, 100.0, "",
                                     "evidence (sum of leg confidences, pairs twice) a seed needs to become a track (0 = rule off)");
  p.seed_min_hits = r.get_int("seed_min_hits", p.seed_min_hits, 1, 1000, "scans",
                              "scans with a hit a seed needs for the evidence rule");
  p.seed_speed_m_s = r.get_double("seed_speed_m_s", p.seed_speed_m_s, 0.0, 10.0, "m/s",
                                  "a seed's gate grows by this times the time since its last hit");
  p.min_detection_rate_legs = r.get_double("min_detection_rate_legs", p.min_detection_rate_legs, 0.0, 1.0, "",
                                           "detection-rate floor while tracks start from legs (single-laser mode)");
  p.use_scan_evidence = r.get_bool("use_scan_evidence", p.use_scan_evidence,
                                   "use the leg scan for free-space / occupancy evidence at undetected tracks");
  p.evidence_radius_m = r.get_double("evidence_radius_m", p.evidence_radius_m, 0.05, 2.0, "m",
                                     "scan points this close to an undetected track support it");
  p.evidence_ring_m = r.get_double("evidence_ring_m", p.evidence_ring_m, 0.05, 3.0, "m",
                                   "isolation test: beams on both sides within this must pass behind the track");
  p.evidence_min_width_m = r.get_double("evidence_min_width_m", p.evidence_min_width_m, 0.0, 1.0, "m",
                                        "supporting points must span at least this (furniture legs are thinner)");
  p.free_space_remove_s = r.get_double("free_space_remove_s", p.free_space_remove_s, 0.0, 60.0, "s",
                                       "a track whose place the laser sees through this long is removed (0 = off)");
  p.max_coast_supported_candidate_s =
      r.get_double("max_coast_supported_candidate_s", p.max_coast_supported_candidate_s, 0.05, 600.0, "s",
                   "coast limit of a candidate still supported by scan points at its place");
  p.max_coast_supported_verified_s =
      r.get_double("max_coast_supported_verified_s", p.max_coast_supported_verified_s, 0.05, 600.0, "s",
                   "coast limit of a verified person still supported by scan points at its place");
  p.support_sd_m = r.get_double("support_sd_m", p.support_sd_m, 0.01, 2.0, "m",
                                "noise of the supporting scan points' mean used as a weak measurement");
}

}  // namespace att::config
