#pragma once
// A population of pointing sessions (issue 15): instead of the paper protocol's one person
// 2 m in front of the robot in one room, each session draws a room (3-8 m, walls and
// furniture), a body (height 1.45-2.0 m, girth 0.7-1.5, handedness, clothing colour and
// NIR reflectivity 0.15-0.8), where the person stands (1.0-4.0 m from the robot, up to 35
// deg off its axis, facing it +-30 deg) and targets all around the person (0-2.2 m high,
// up to 135 deg from the facing direction, across the body included). The robot's head
// follows the gaze scheduler as in the daemon (ExperimentOptions::gaze). Deterministic in
// (seed, session). Scoring per point action, overall and per bin (distance, height,
// handedness, reflectivity, off-axis angle, target direction).
#include <array>
#include <string>
#include <vector>

#include "tools/bench_pointing/experiment.hpp"

namespace att::pointing_eval {

struct PopulationOptions {
  std::uint64_t seed = 1;
  int sessions = 24;
  int gestures_per_session = 8;
  double distance_min_m = 1.0, distance_max_m = 4.0;  ///< person distance from the robot
  std::string tof = "sr4000";
  double tof_amplitude_min = kPointingTofAmplitudeMin;  ///< ExperimentOptions::tof_amplitude_min
  int only_session = -1;  ///< >= 0: simulate only this session (debugging)
  bool verbose = true;
};

/// What was drawn for one session (the bins' variables).
struct SessionDraw {
  int session = 0;
  double distance_m = 0;      ///< person from the robot (horizontal)
  double off_axis_deg = 0;    ///< person's bearing from the robot's forward axis
  double facing_deg = 0;      ///< body yaw relative to facing the robot exactly
  double height_m = 0, girth = 0, shoulder_width_m = 0;
  bool right_handed = true;
  double reflectivity = 0;    ///< clothing NIR reflectivity
  double room_x_m = 0, room_y_m = 0;  ///< room size
  int furniture = 0;
  double yaw_rad = 0;         ///< body facing (world)
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
};

/// Session i of the population (room, targets, the person's script) and its draw.
sim::Scenario make_population_scenario(const PopulationOptions& o, int i, SessionDraw* draw = nullptr);

/// Simulates the sessions [0, sessions) (or only_session) through the pipeline with the
/// gaze scheduler steering the head. Run names are "pop<seed>_<i>".
std::vector<PersonRun> run_population(const PopulationOptions& o, const cp::PointingParams& params,
                                      const std::function<void(const cp::PointingPipeline&, int, int)>& debug = {});

/// One point action of the population, scored.
struct PopulationGesture {
  int session = 0, index = 0;
  SessionDraw draw;
  double target_azimuth_deg = 0;  ///< target from the person, relative to the facing direction (+ = left)
  double target_height_m = 0;
  std::string direction;          ///< "front", "arm side", "across", "behind"
  bool detected = false, target_ok = false;
  double eh_e_d_m = 0, eh_e_theta_deg = 0, el_e_d_m = 0, el_e_theta_deg = 0;
  double eh_perception_deg = 0, el_perception_deg = 0;
  double target_distance_m = 0;   ///< eye -> target
  double hold_arm_rate = 0;       ///< share of the labelled hold's frames with an arm
  double hold_cut_rate = 0;       ///< ... with a cut hand (of those with an arm)
  double hold_head_rate = 0;      ///< ... with a valid head
  double hold_hand_err_m = 0;     ///< mean |hand - true hand| over the hold's arm frames
  double hold_r_m = 0, hold_phi_deg = 0, hold_v_m_s = 0;  ///< mean features over the hold's arm frames
  double hold_posterior_max = 0;  ///< max HMM hold posterior in the labelled hold
  double pipeline_ms = 0;         ///< the session's mean per-frame time (wall)
};

/// Why a point action gave no gesture, from its hold-phase record (the first that applies):
/// "no head" (a head in < 50 % of the labelled hold's frames), "no arm" (an arm in < 50 %),
/// "cut" (> 50 % of those arms with a cut hand), "HMM" (the hold posterior never passed
/// 0.5), else "rules" (a hold decoded, no ray passed the gesture rules). "" if detected.
const char* miss_cause(const PopulationGesture& g);
inline constexpr const char* kMissCauses[] = {"no head", "no arm", "cut", "HMM", "rules"};

struct PopulationBin {
  std::string dimension, name;
  int actions = 0, gestures = 0, targets_ok = 0, over15 = 0;
  double e_d_mean_m = 0, e_theta_mean_deg = 0, el_e_d_mean_m = 0, el_e_theta_mean_deg = 0;
  double perception_eh_mean_deg = 0, perception_el_mean_deg = 0, perception_eh_max_deg = 0;
  double ms_mean = 0;  ///< mean of the sessions' per-frame times over the bin's actions
  int misses[5] = {};  ///< point actions without a gesture per miss_cause(), in kMissCauses order
  double rate() const { return actions ? static_cast<double>(gestures) / actions : 0; }
  double target_rate() const { return gestures ? static_cast<double>(targets_ok) / gestures : 0; }
};

struct PopulationResult {
  std::vector<PopulationGesture> gestures;  ///< every point action
  PopulationBin overall;
  std::vector<PopulationBin> bins;          ///< dimensions in a fixed order, bins in order
};

/// Scores runs made by run_population() with the same options (draws re-made from the
/// seed; throws std::invalid_argument if a run's name does not match).
PopulationResult population_accuracy(const PopulationOptions& o, const std::vector<PersonRun>& runs,
                                     const cp::PointingParams& params, const cp::PhaseHmm& model);

/// Fig. 5-like plot against the person's distance from the robot: share of point actions
/// with a gesture, eye-hand / elbow-hand e_theta and perception error (mean +- sd per 0.5 m).
bool write_population_plot(const PopulationResult& r, const std::string& path, const std::string& title);

}  // namespace att::pointing_eval
