#pragma once
// The paper's pointing experiments (Sec. VI-A, VI-B) in simulation, shared by
// `attention-eval pointing|gestures` and `attention-train pointing`: builds the seeded
// scenarios (16 persons of different builds, 24 gestures each towards 20 targets at
// 0 / 0.8 / 1.5 / 2 m, >= 0.5 m apart, in random order without immediate repeats, the
// person 2 m in front of the robot), runs the ToF camera in lockstep through the
// PointingPipeline once per person and records per-frame arm observations with the
// simulator's ground truth. The phase detector is then replayed on the records with any
// model (train on some persons, test on others) without re-rendering.
#include <functional>
#include <string>
#include <vector>

#include "core/pointing/gesture.hpp"
#include "core/pointing/pointing_pipeline.hpp"
#include "drivers/sim/world.hpp"

namespace att::pointing_eval {

namespace cp = core::pointing;

/// The camera's amplitude threshold in the pointing experiments (issue 15): the SR4000's
/// amplitude threshold is a driver setting (libMesaSR); the profile's 0.02 (of a white
/// surface at 1 m) removes dark clothes beyond ~2.7 m and faces and hair beyond ~3.5 m.
/// The experiments run the camera at 0.002 (twice the amplitude noise floor) and let the
/// pipeline's distance-independent threshold (BodyParams::min_amplitude_at_1m) decide.
inline constexpr double kPointingTofAmplitudeMin = 0.002;

struct ExperimentOptions {
  std::uint64_t seed = 1;
  int persons = 16;
  int gestures_per_person = 24;
  double distance_min_m = 2.0;   ///< person distance from the robot, drawn per person in [min, max]
  double distance_max_m = 2.0;
  std::string tof = "sr4000";    ///< "sr4000" or "modern"
  /// >= 0: the simulated camera's amplitude threshold (TofProfile::amplitude_min, the
  /// driver setting below which pixels carry no depth) instead of the profile's (0.02).
  double tof_amplitude_min = kPointingTofAmplitudeMin;
  bool faces_away = false;       ///< persons turned 45-70 deg away from the robot
  bool second_person = false;    ///< a bystander in view beside the person
  std::string scenario_file;     ///< run this file's people and targets instead (room included)
  int first_person = 0;          ///< simulate persons [first_person, persons)
  bool verbose = true;           ///< progress on stderr
  /// The robot's head as in the daemon: core::gaze::GazeScheduler with the person as a
  /// verified track (true position, face height = true head height) and, while the
  /// pipeline sees an arm, the gesture focus on its head and hand (daemon.cpp). false =
  /// the paper protocol's fixed look at the person's upper body (1.30 m).
  bool gaze = false;
};

/// Per-frame record (odometry frame; odom = world for the non-moving robot).
struct FrameRecord {
  double t_s = 0;
  cp::ArmObservation obs;
  bool head_valid = false;
  bool from_face = false;
  sim::GesturePhase truth = sim::GesturePhase::kNone;
  int truth_target = -1;  ///< index into PersonRun::targets during a point action
  Eigen::Vector3d eye = Eigen::Vector3d::Zero(), elbow = Eigen::Vector3d::Zero(), hand = Eigen::Vector3d::Zero();
  Eigen::Vector3d head_truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d fingertip = Eigen::Vector3d::Zero(), shoulder = Eigen::Vector3d::Zero();
  /// Whether the simulated body's hand / fingertip / elbow project into the ToF image.
  bool hand_in_view = true, fingertip_in_view = true, elbow_in_view = true;
};

/// One labelled gesture of the ground truth: frame indices [begin, end) of the whole
/// point action, [hold_begin, hold_end) of its hold phase.
struct TruthGesture {
  int target = -1;
  int begin = 0, hold_begin = 0, hold_end = 0, end = 0;
};

struct PersonRun {
  int person = 0;
  std::string name;
  std::vector<cp::Target> targets;  ///< odom frame
  std::vector<FrameRecord> frames;
  std::vector<TruthGesture> gestures;
  long face_detector_runs = 0;
  double pipeline_ms_mean = 0;
};

/// Builds person i's scenario (room, targets, the person's script; the bystander if
/// asked). Deterministic in (options.seed, i).
sim::Scenario make_scenario(const ExperimentOptions& o, int i);
sim::SensorProfiles sensors_for(const std::string& tof, double tof_amplitude_min = -1);

/// Called after every frame with the pipeline, the frame index and the frame's record.
using DebugFrameFn = std::function<void(const cp::PointingPipeline&, int, const FrameRecord&)>;
/// Simulates one scenario through the pipeline. `debug_frame`, if set, is called with
/// the pipeline after every frame (debug PNGs).
PersonRun run_scenario(const sim::Scenario& sc, const ExperimentOptions& o, const cp::PointingParams& params,
                       int person_index, const DebugFrameFn& debug_frame = {});

/// All persons of the experiment (or of --scenario FILE: one run per person in it).
std::vector<PersonRun> run_experiment(const ExperimentOptions& o, const cp::PointingParams& params,
                                      const std::function<void(const cp::PointingPipeline&, int, int)>& debug = {});

/// Binary cache of simulated runs (the records do not depend on the HMM model, so the
/// accuracy and recognition experiments and model variants can share one simulation).
/// Throws std::runtime_error naming the path on failure or a format mismatch.
void save_runs(const std::string& path, const std::vector<PersonRun>& runs);
std::vector<PersonRun> load_runs(const std::string& path);

/// Hand speed (m/s, of the simulated body's true hand) below which the frames at the ends
/// of a labelled preparation / retraction are relabelled by what the arm does (see
/// training_data()).
inline constexpr double kStillHandSpeedMS = 0.10;

/// Training sequences (features + phases) from runs. The simulator labels the phases by
/// its motion schedule: preparation and retraction are smoothstep motions, so their first
/// and last frames are kinematically still (the arm still hanging at the start of the
/// preparation, already at the hold pose at its end; likewise for the retraction). The
/// paper labelled the hold phase by hand, i.e. by what the arm does. With
/// `still_speed_m_s` > 0 the still frames (true hand speed below it) at the start of a
/// preparation and at the end of a retraction become rest, those at the end of a
/// preparation and at the start of a retraction become hold. 0 = the simulator's labels.
std::vector<cp::LabelledSequence> training_data(const std::vector<PersonRun>& runs,
                                                double still_speed_m_s = kStillHandSpeedMS);

/// A gesture found when replaying the detector, with the frame index.
struct Detection {
  int frame = 0;
  cp::PointingGesture g;
};
/// Replays the detector over a run; also returns, per frame, whether the decoded phase is hold.
std::vector<Detection> replay(const PersonRun& run, const cp::PointingParams& params, const cp::PhaseHmm& model,
                              std::vector<std::uint8_t>* hold_frames = nullptr);

/// Accuracy figures (paper Table I) over runs.
struct RayStats {
  double e_d_mean_m = 0, e_d_sd_m = 0, e_theta_mean_deg = 0, e_theta_sd_deg = 0, target_rate = 0;
  double perception_deg = 0;  ///< mean angle estimated ray vs the body's true line
  double perception_median_deg = 0;
};
/// Where the perception error comes from: per stage, the estimated point (averaged over
/// the gesture's hold run, as reported) against the simulated body's truth, in metres,
/// over the matched gestures. Mean and median; `wrong_*` = share of gestures whose error
/// exceeds 15 cm (a wrong segment rather than noise).
struct StageError {
  double mean_m = 0, median_m = 0, wrong_rate = 0;
};
struct StageErrors {
  StageError head_vs_eye, head_vs_head_centre, hand_vs_hand, hand_vs_fingertip, elbow_vs_elbow, shoulder_vs_shoulder;
  /// Angle (deg) of the eye-hand ray when only one stage is estimated and the others
  /// are the truth: isolates each stage's share of the eye-hand perception error.
  double eye_hand_deg_head_only = 0, eye_hand_deg_hand_only = 0, elbow_hand_deg_elbow_only = 0;
};
/// One matched gesture, for the tail analysis (`attention-eval pointing --gestures-csv`).
struct GestureDetail {
  int person = 0, truth_index = 0, frame = 0;
  std::string target;
  double target_distance_m = 0;        ///< eye -> target
  double target_azimuth_deg = 0;       ///< horizontal angle of eye -> target from the facing direction
  bool across_body = false;            ///< target on the other side than the pointing shoulder
  double eye_hand_perception_deg = 0, elbow_hand_perception_deg = 0;
  double head_err_m = 0;               ///< vs the true head centre
  double hand_err_m = 0, hand_to_elbow_m = 0, hand_to_arm_m = 0;  ///< hand vs true hand, true elbow, true arm polyline
  double hand_along_arm = 0;           ///< where on the true arm (0 shoulder, 1 elbow, 2 hand, 3 fingertip)
  double elbow_err_m = 0;
  double true_eye_hand_m = 0;          ///< |true hand - true eye|
  double est_hand_head_m = 0, est_elbow_head_m = 0;  ///< reported hand / elbow to reported head
  double hand_at_border_rate = 0, arm_at_border_rate = 0, fingertip_out_rate = 0, hand_out_rate = 0;  ///< over the hold run
  double hand_cut_rate = 0;            ///< share of the hold run's frames with ArmObservation::hand_cut
  std::string category;                ///< tail class (perception > 15 deg), "" otherwise
};

struct AccuracyResult {
  RayStats eye_hand, elbow_hand;
  StageErrors stages;
  int gestures = 0;        ///< matched gestures (the statistics' N)
  int truth_gestures = 0;  ///< point actions in the ground truth
  int missed = 0;
  double face_frames_rate = 0;  ///< share of frames with a valid head
  // For the plot: per gesture (eye-hand): distance person -> target, e_d, e_theta.
  std::vector<std::array<double, 5>> per_gesture;  ///< dist_m, eh_e_d, eh_e_theta_deg, el_e_d, el_e_theta_deg
  std::vector<GestureDetail> details;              ///< per matched gesture, same order
};

/// Tail class of a gesture whose eye-hand perception error exceeds 15 deg (first match):
/// "head off" (head > 10 cm from the true head centre), "hand outside view" (true
/// fingertip outside the image in >= half of the hold run), "hand at border" (the hand
/// band touches the image border in >= half of the run), "hand at elbow" (within 12 cm of
/// the true elbow), "hand on own arm" (within 10 cm of the true shoulder-elbow-hand
/// polyline), "off the arm" (another segment: other arm, torso, head), "hand ok" (hand
/// within 15 cm: the ray is short or the head is off sideways).
std::string tail_category(const GestureDetail& d);
AccuracyResult accuracy(const std::vector<PersonRun>& runs, const cp::PointingParams& params, const cp::PhaseHmm& model);

/// Recognition figures (paper VI-B) over runs.
/// Per ground-truth gesture of the recognition replay (`attention-eval gestures
/// --gestures-csv`): what the HMM and the detector's rules did with its hold phase.
struct RecognitionDetail {
  int person = 0, truth_index = 0;
  std::string outcome;          ///< "detected", "missed", "too short", "no ray"
  int truth_hold_frames = 0;    ///< labelled hold [hold_begin, hold_end)
  int hmm_hold_frames = 0;      ///< frames of the labelled hold decoded as hold (posterior > threshold)
  int hmm_hold_run_max = 0;     ///< longest run of decoded hold frames in the point action
  int hold_arm_frames = 0;      ///< decoded hold frames in the labelled hold with an arm
  int hold_uncut_frames = 0;    ///< ... whose hand is also no cut
  int detection_delay = 0;      ///< detection frame - hold_begin (detected only)
  int first_hmm_hold = -1;      ///< first decoded hold frame in the action - hold_begin (-1: none)
  double hold_posterior_max = 0;  ///< max hold posterior in the labelled hold
  double arm_rate = 0, cut_rate = 0;  ///< over the labelled hold
  double r_m = 0, phi_deg = 0, v_m_s = 0;  ///< means over the labelled hold's arm frames
  int max_still_window = 0;     ///< longest run of uncut arm frames in the labelled hold whose hands stay within the spread
};

/// A labelled gesture without a reported gesture is, by its labelled hold frames that the
/// HMM decoded as hold *with an arm observed*: none = "missed" (also when the decoder only
/// passed through hold on frames without an arm, on its way back to rest), fewer than
/// PhaseParams::min_hold_frames = "too short" (the paper's class), at least that many =
/// "no ray" (the hold was recognised, but no frame window passed the ray rules:
/// hand at rest, hand no cut). Before 14 Dec 2026 "too short" was any decoded hold frame
/// in the labelled hold, which counted the last two classes and some misses as too short.
struct RecognitionResult {
  int test_gestures = 0, detected = 0, missed = 0, too_short = 0, no_ray = 0, false_detections = 0;
  int too_short_old = 0;  ///< the old definition (any decoded hold frame in the labelled hold)
  std::vector<RecognitionDetail> details;  ///< per ground-truth gesture
};
RecognitionResult recognition(const std::vector<PersonRun>& runs, const cp::PointingParams& params,
                              const cp::PhaseHmm& model);

/// Fig. 5-like plot (OpenCV): e_d and e_theta against the distance to the target, both rays.
bool write_error_plot(const AccuracyResult& r, const std::string& path);

}  // namespace att::pointing_eval
