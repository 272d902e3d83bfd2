// attention-eval pointing | gestures: the paper's experiments VI-A and VI-B in
// simulation (issue 5). Results on stdout (text, or JSON with --json), progress on stderr.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/pointing/pointing_pipeline.hpp"
#include "tools/bench_pointing/experiment.hpp"
#include "tools/bench_pointing/population.hpp"
#include "tools/common/cli.hpp"
#include "tools/eval/commands.hpp"

#ifndef ATT_POINTING_DEFAULT_MODEL
#define ATT_POINTING_DEFAULT_MODEL "config/models/pointing_hmm.yaml"
#endif

namespace att::eval {

namespace {

namespace pe = pointing_eval;
namespace cp = core::pointing;

struct Args {
  bool json = false;
  std::string scenario, plot, model = ATT_POINTING_DEFAULT_MODEL, debug_dir, save_runs, load_runs, gestures_csv;
  pe::ExperimentOptions exp;
  int debug_every = 30;
  double hold_spread_m = -1;  ///< < 0: the default of PhaseParams
  bool hold_spread_range = false;  ///< phase.hold_spread_with_range true for this run
  bool reject_border = false, keep_cut = false;
  double hold_posterior = -1;        ///< < 0: the default of PhaseParams
  double min_amplitude_at_1m = -1;   ///< < 0: the default of BodyParams
  double bridge_no_depth_m = -1;     ///< < 0: the default of BodyParams
  int hand_median = -1;              ///< < 1: the default of PhaseParams
  std::array<int, cp::kPhaseCount> states{};  ///< gestures: HMM states per phase (0: default topology)
  bool on_train = false;             ///< gestures: score on the training persons (threshold choice)
  double still_speed = pe::kStillHandSpeedMS;  ///< gestures: relabelling of the training phases (0 = simulator's)
  int population = 0;                ///< pointing: > 0 = this many population sessions instead of the paper protocol
  pe::PopulationOptions pop;
  bool seed_given = false, distance_given = false;
};

cp::PointingParams params_of(const Args& a) {
  cp::PointingParams p;
  if (a.hold_spread_m >= 0) p.phase.hold_max_hand_spread_m = a.hold_spread_m;
  if (a.hold_spread_range) p.phase.hold_spread_with_range = true;
  if (a.reject_border) p.phase.reject_hand_at_border = true;
  if (a.keep_cut) p.phase.reject_cut_hand = false;
  if (a.hold_posterior >= 0) p.phase.hold_posterior_min = a.hold_posterior;
  if (a.min_amplitude_at_1m >= 0) p.body.min_amplitude_at_1m = a.min_amplitude_at_1m;
  if (a.bridge_no_depth_m >= 0) p.body.shoulder_bridge_no_depth_m = a.bridge_no_depth_m;
  if (a.hand_median >= 1) p.phase.hand_median_frames = a.hand_median;
  return p;
}

void usage(const char* cmd, bool gestures) {
  std::printf(
      "usage: attention-eval %s [--json] [--tof sr4000|modern] [--seed N] [--persons N]\n"
      "%s"
      "       [--distance MIN[:MAX]] [--faces-away] [--second-person]\n"
      "\n%s\n"
      "  --json             results as one JSON object on stdout\n"
      "  --tof PROFILE      simulated ToF camera: sr4000 (176x144, default) or modern (512x424)\n"
      "  --seed N           experiment seed (targets, persons, orders); default 1\n"
      "  --persons N        number of persons (default 16)\n"
      "  --distance A[:B]   person distance from the robot in m, drawn per person in [A, B] (default 2)\n"
      "  --faces-away       persons turned 45-70 deg away from the robot\n"
      "  --second-person    a bystander in view\n"
      "  --save-runs FILE   also write the simulated per-frame records to FILE (binary cache)\n"
      "  --load-runs FILE   replay the records of FILE instead of simulating (options that shape\n"
      "                     the simulation are then those of the run that wrote it)\n"
      "  --hold-spread M    phase.hold_max_hand_spread_m for this run (0 = report at the 4th hold frame)\n"
      "  --hold-spread-range  phase.hold_spread_with_range true for this run (the spread grows with range^2\n"
      "                     beyond phase.hand_median_ref_range_m; needs a simulation, not --load-runs)\n"
      "  --reject-border    phase.reject_hand_at_border true for this run\n"
      "  --keep-cut         phase.reject_cut_hand false for this run\n"
      "  --hold-posterior P phase.hold_posterior_min for this run\n"
      "  --hand-median N    phase.hand_median_frames for this run (1 = the raw hand)\n"
      "  --min-amplitude-at-1m A  body.min_amplitude_at_1m for this run (0 = only the camera's threshold)\n"
      "  --bridge-no-depth M  body.shoulder_bridge_no_depth_m for this run (0 = off)\n"
      "  --tof-amplitude-min A    the simulated camera's amplitude threshold (default 0.002; -1 = the profile's 0.02)\n"
      "  --states R,P,H,T   gestures: HMM states of rest, preparation, hold, retraction (default: the model's)\n"
      "  --on-train         gestures: score on the training persons (to choose settings without the test persons)\n"
      "  --still-speed V    gestures: training labels, still hand frames (true speed < V m/s) at the ends of a\n"
      "                     preparation / retraction relabelled rest / hold (default 0.10; 0 = the simulator's)\n"
      "  --population N     pointing: N sessions of the population (issue 15: rooms, bodies, distances 1-4 m,\n"
      "                     off-axis, targets all around, gaze scheduler) instead of the paper protocol;\n"
      "                     per-bin report. Development seeds 1-99, held-out seeds 1001-1099 (docs/eval/pointing.md)\n"
      "  --session-gestures K  population: point actions per session (default 8)\n"
      "  --only-session I   population: simulate session I only (with --debug-png)\n"
      "  --gestures-csv F   pointing: one CSV row per matched gesture (errors, tail class, border flags);\n"
      "                     with --population one row per point action (bins, outcome, errors, hold-phase rates);\n"
      "                     gestures: one row per test gesture (HMM hold frames, cut / still frames, features)\n",
      cmd,
      gestures ? ""
               : "       [--scenario FILE | --population N [--session-gestures K] [--only-session I]]\n"
                 "       [--plot PNG] [--model FILE] [--debug-png DIR [--debug-every N]]\n",
      gestures ? "HMM gesture recognition (paper VI-B): train on the first half of the persons' gestures,\n"
                 "test on the other half; hold phases detected, missed, too short, false detections."
               : "Pointing accuracy (paper VI-A, Table I, Fig. 5): e_d and e_theta of the eye-hand and\n"
                 "elbow-hand rays against the true target, target identification rate, and the perception\n"
                 "error against the simulated body's true eye-hand / elbow-hand lines.");
  if (!gestures)
    std::printf(
        "  --scenario FILE    run the people and targets of this scenario file (one run per person)\n"
        "  --plot PNG         errors against the distance to the target (like the paper's Fig. 5)\n"
        "  --model FILE       HMM model (default %s)\n"
        "  --debug-png DIR    write the pipeline's debug view (Fig. 3) every N-th frame of the first person\n",
        ATT_POINTING_DEFAULT_MODEL);
}

Args parse(int argc, char** argv, bool gestures) {
  Args a;
  for (tools::ArgCursor args(argc, argv); args.next();) {
    const std::string& s = args.option();
    if (s == "--help" || s == "-h") {
      usage(argv[0], gestures);
      std::exit(0);
    } else if (s == "--json") a.json = true;
    else if (s == "--tof") a.exp.tof = args.value();
    else if (s == "--tof-amplitude-min") a.exp.tof_amplitude_min = args.real();
    else if (s == "--min-amplitude-at-1m") a.min_amplitude_at_1m = args.real();
    else if (s == "--bridge-no-depth") a.bridge_no_depth_m = args.real();
    else if (s == "--hand-median") a.hand_median = args.integer();
    else if (s == "--seed") a.exp.seed = args.u64(), a.seed_given = true;
    else if (s == "--persons") a.exp.persons = args.integer();
    else if (s == "--distance") {
      const std::string v = args.value();
      const auto c = v.find(':');
      a.exp.distance_min_m = tools::ArgCursor::parse_real(s, v.substr(0, c));
      a.exp.distance_max_m =
          c == std::string::npos ? a.exp.distance_min_m : tools::ArgCursor::parse_real(s, v.substr(c + 1));
      a.distance_given = true;
    }
    else if (!gestures && s == "--population") a.population = args.integer();
    else if (!gestures && s == "--session-gestures") a.pop.gestures_per_session = args.integer();
    else if (!gestures && s == "--only-session") a.pop.only_session = args.integer(); else if (s == "--faces-away") a.exp.faces_away = true;
    else if (s == "--second-person") a.exp.second_person = true;
    else if (s == "--save-runs") a.save_runs = args.value();
    else if (s == "--hold-spread") a.hold_spread_m = args.real();
    else if (s == "--hold-spread-range") a.hold_spread_range = true;
    else if (s == "--reject-border") a.reject_border = true;
    else if (s == "--keep-cut") a.keep_cut = true;
    else if (s == "--load-runs") a.load_runs = args.value();
    else if (s == "--hold-posterior") a.hold_posterior = args.real();
    else if (gestures && s == "--on-train") a.on_train = true;
    else if (gestures && s == "--still-speed") a.still_speed = args.real();
    else if (gestures && s == "--states") {
      const std::string v = args.value();
      if (std::sscanf(v.c_str(), "%d,%d,%d,%d", &a.states[0], &a.states[1], &a.states[2], &a.states[3]) != 4)
        throw std::invalid_argument("--states needs R,P,H,T (states of rest, preparation, hold, retraction)");
    }
    else if (!gestures && s == "--scenario") a.exp.scenario_file = args.value();
    else if (!gestures && s == "--plot") a.plot = args.value();
    else if (!gestures && s == "--model") a.model = args.value();
    else if (!gestures && s == "--debug-png") a.debug_dir = args.value();
    else if (s == "--gestures-csv") a.gestures_csv = args.value();
    else if (!gestures && s == "--debug-every") a.debug_every = std::max(1, args.integer());
    else throw std::invalid_argument("unknown option '" + s + "' (see --help)");
  }
  if (a.exp.persons < (gestures ? 2 : 1)) throw std::invalid_argument("--persons too small");
  pe::sensors_for(a.exp.tof);  // validates --tof
  if (a.population < 0) throw std::invalid_argument("--population needs a positive number of sessions");
  if (a.population > 0) {
    if (!a.exp.scenario_file.empty()) throw std::invalid_argument("--population and --scenario exclude each other");
    if (a.pop.gestures_per_session < 1) throw std::invalid_argument("--session-gestures must be >= 1");
    if (a.pop.only_session >= a.population) throw std::invalid_argument("--only-session must be below --population");
    a.pop.sessions = a.population;
    a.pop.seed = a.exp.seed;
    a.pop.tof = a.exp.tof;
    a.pop.tof_amplitude_min = a.exp.tof_amplitude_min;
    if (a.distance_given) {
      a.pop.distance_min_m = a.exp.distance_min_m;
      a.pop.distance_max_m = a.exp.distance_max_m;
      if (a.pop.distance_max_m - a.pop.distance_min_m < 0.5)
        throw std::invalid_argument("--distance with --population needs a range of at least 0.5 m");
    }
  }
  return a;
}

std::vector<pe::PersonRun> get_runs(const Args& a, const cp::PointingParams& params,
                                    const std::function<void(const cp::PointingPipeline&, int, int)>& dbg = {}) {
  if (!a.load_runs.empty()) {
    auto runs = pe::load_runs(a.load_runs);
    std::fprintf(stderr, "pointing: %zu runs from %s\n", runs.size(), a.load_runs.c_str());
    return runs;
  }
  auto runs = pe::run_experiment(a.exp, params, dbg);
  if (!a.save_runs.empty()) pe::save_runs(a.save_runs, runs);
  return runs;
}

// Tail classes (perception > 15 deg) in a fixed order, with counts.
std::vector<std::pair<std::string, int>> tail_counts(const pe::AccuracyResult& r) {
  std::vector<std::pair<std::string, int>> c = {{"head off", 0},      {"hand outside view", 0}, {"hand at border", 0},
                                                {"hand ok", 0},       {"hand at elbow", 0},     {"hand on own arm", 0},
                                                {"off the arm", 0}};
  for (const auto& d : r.details)
    for (auto& [name, n] : c) n += d.category == name ? 1 : 0;
  return c;
}

void write_gestures_csv(const pe::AccuracyResult& r, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  std::fprintf(f, "person,gesture,frame,target,target_distance_m,target_azimuth_deg,across_body,eye_hand_perception_deg,"
                  "elbow_hand_perception_deg,head_err_m,hand_err_m,hand_to_elbow_m,hand_to_arm_m,hand_along_arm,"
                  "elbow_err_m,true_eye_hand_m,est_hand_head_m,est_elbow_head_m,hand_at_border_rate,"
                  "arm_at_border_rate,fingertip_out_rate,hand_out_rate,hand_cut_rate,category\n");
  for (const auto& d : r.details)
    std::fprintf(f, "%d,%d,%d,%s,%.3f,%.1f,%d,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,%.2f,%.3f,%.3f,%.3f,%.3f,%.2f,%.2f,%.2f,%.2f,%.2f,%s\n",
                 d.person, d.truth_index, d.frame, d.target.c_str(), d.target_distance_m, d.target_azimuth_deg,
                 d.across_body ? 1 : 0, d.eye_hand_perception_deg, d.elbow_hand_perception_deg, d.head_err_m,
                 d.hand_err_m, d.hand_to_elbow_m, d.hand_to_arm_m, d.hand_along_arm, d.elbow_err_m, d.true_eye_hand_m,
                 d.est_hand_head_m, d.est_elbow_head_m, d.hand_at_border_rate, d.arm_at_border_rate,
                 d.fingertip_out_rate, d.hand_out_rate, d.hand_cut_rate, d.category.c_str());
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write '" + path + "'");
}

void print_ray(const char* name, const pe::RayStats& r, bool last) {
  std::printf("\"%s\": {\"e_d_mean_m\": %.4f, \"e_d_sd_m\": %.4f, \"e_theta_mean_deg\": %.3f, \"e_theta_sd_deg\": %.3f, "
              "\"target_rate\": %.4f}%s",
              name, r.e_d_mean_m, r.e_d_sd_m, r.e_theta_mean_deg, r.e_theta_sd_deg, r.target_rate, last ? "" : ", ");
}

void print_bin_json(const pe::PopulationBin& b) {
  std::printf("{\"bin\": \"%s\", \"actions\": %d, \"gestures\": %d, \"gesture_rate\": %.4f, \"target_rate\": %.4f, "
              "\"e_d_mean_m\": %.4f, \"e_theta_mean_deg\": %.3f, \"elbow_e_d_mean_m\": %.4f, \"elbow_e_theta_mean_deg\": %.3f, "
              "\"perception_eye_hand_deg\": %.3f, \"perception_elbow_hand_deg\": %.3f, \"perception_eye_hand_max_deg\": %.3f, "
              "\"over_15_deg\": %d, \"pipeline_ms\": %.3f, \"misses\": {",
              b.name.c_str(), b.actions, b.gestures, b.rate(), b.target_rate(), b.e_d_mean_m, b.e_theta_mean_deg,
              b.el_e_d_mean_m, b.el_e_theta_mean_deg, b.perception_eh_mean_deg, b.perception_el_mean_deg,
              b.perception_eh_max_deg, b.over15, b.ms_mean);
  for (std::size_t k = 0; k < std::size(pe::kMissCauses); ++k)
    std::printf("%s\"%s\": %d", k ? ", " : "", pe::kMissCauses[k], b.misses[k]);
  std::printf("}}");
}

void print_bin_row(const pe::PopulationBin& b) {
  if (b.actions == 0) {
    std::printf("  %-12s %4d\n", b.name.c_str(), 0);
    return;
  }
  std::printf("  %-12s %4d %4d %6.1f%% %6.1f%% %6.2f %6.1f %6.2f %6.1f %6.1f %6.1f %6.1f %4d %6.2f\n", b.name.c_str(),
              b.actions, b.gestures, 100 * b.rate(), 100 * b.target_rate(), b.e_d_mean_m, b.e_theta_mean_deg,
              b.el_e_d_mean_m, b.el_e_theta_mean_deg, b.perception_eh_mean_deg, b.perception_el_mean_deg,
              b.perception_eh_max_deg, b.over15, b.ms_mean);
}

int population(const Args& a, const cp::PointingParams& params, const cp::PhaseHmm& model) {
  std::function<void(const cp::PointingPipeline&, int, int)> dbg;
  if (!a.debug_dir.empty()) {
    std::filesystem::create_directories(a.debug_dir);
    dbg = [&](const cp::PointingPipeline& pp, int session, int frame) {
      if (frame % a.debug_every != 0) return;
      char name[64];
      std::snprintf(name, sizeof name, "/pop_s%03d_%05d.png", session, frame);
      pp.write_debug_png(a.debug_dir + name);
    };
  }
  std::vector<pe::PersonRun> runs;
  if (!a.load_runs.empty()) {
    runs = pe::load_runs(a.load_runs);
    std::fprintf(stderr, "population: %zu runs from %s\n", runs.size(), a.load_runs.c_str());
  } else {
    runs = pe::run_population(a.pop, params, dbg);
    if (!a.save_runs.empty()) pe::save_runs(a.save_runs, runs);
  }
  const pe::PopulationResult r = pe::population_accuracy(a.pop, runs, params, model);
  if (!a.gestures_csv.empty()) {
    std::FILE* f = std::fopen(a.gestures_csv.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write '" + a.gestures_csv + "'");
    std::fprintf(f, "session,gesture,distance_m,off_axis_deg,facing_deg,height_m,girth,hand,reflectivity,room_x_m,room_y_m,"
                    "target_azimuth_deg,target_height_m,direction,detected,target_ok,eh_e_d_m,eh_e_theta_deg,el_e_d_m,"
                    "el_e_theta_deg,eh_perception_deg,el_perception_deg,hold_arm_rate,hold_cut_rate,hold_head_rate,"
                    "hold_hand_err_m,hold_r_m,hold_phi_deg,hold_v_m_s,hold_posterior_max,pipeline_ms,miss_cause\n");
    for (const auto& g : r.gestures)
      std::fprintf(f, "%d,%d,%.3f,%.1f,%.1f,%.3f,%.2f,%s,%.2f,%.2f,%.2f,%.1f,%.2f,%s,%d,%d,%.3f,%.2f,%.3f,%.2f,%.2f,%.2f,%.2f,%.2f,"
                      "%.2f,%.3f,%.3f,%.1f,%.3f,%.3f,%.3f,%s\n",
                   g.session, g.index, g.draw.distance_m, g.draw.off_axis_deg, g.draw.facing_deg, g.draw.height_m,
                   g.draw.girth, g.draw.right_handed ? "right" : "left", g.draw.reflectivity, g.draw.room_x_m,
                   g.draw.room_y_m, g.target_azimuth_deg, g.target_height_m, g.direction.c_str(), g.detected ? 1 : 0,
                   g.target_ok ? 1 : 0, g.eh_e_d_m, g.eh_e_theta_deg, g.el_e_d_m, g.el_e_theta_deg, g.eh_perception_deg,
                   g.el_perception_deg, g.hold_arm_rate, g.hold_cut_rate, g.hold_head_rate, g.hold_hand_err_m,
                   g.hold_r_m, g.hold_phi_deg, g.hold_v_m_s, g.hold_posterior_max, g.pipeline_ms, pe::miss_cause(g));
    if (std::fclose(f) != 0) throw std::runtime_error("cannot write '" + a.gestures_csv + "'");
  }
  char title[200];
  std::snprintf(title, sizeof title, "pointing population, seed %llu, %zu sessions, %s ToF: %d of %d point actions gave a gesture",
                static_cast<unsigned long long>(a.pop.seed), runs.size(), a.pop.tof.c_str(), r.overall.gestures,
                r.overall.actions);
  if (!a.plot.empty() && !pe::write_population_plot(r, a.plot, title))
    throw std::runtime_error("cannot write plot '" + a.plot + "'");
  if (a.json) {
    std::printf("{\"population\": {\"seed\": %llu, \"sessions\": %zu, \"gestures_per_session\": %d, \"tof\": \"%s\", "
                "\"distance_m\": [%.2f, %.2f]}, \"overall\": ",
                static_cast<unsigned long long>(a.pop.seed), runs.size(), a.pop.gestures_per_session, a.pop.tof.c_str(),
                a.pop.distance_min_m, a.pop.distance_max_m);
    print_bin_json(r.overall);
    std::printf(", \"bins\": {");
    std::string dim;
    for (const auto& b : r.bins) {
      if (b.dimension != dim) {
        std::printf("%s\"%s\": [", dim.empty() ? "" : "], ", b.dimension.c_str());
        dim = b.dimension;
      } else {
        std::printf(", ");
      }
      print_bin_json(b);
    }
    std::printf("%s}}\n", dim.empty() ? "" : "]");
  } else {
    std::printf("pointing population (seed %llu, %zu sessions x %d point actions, %s ToF, gaze scheduler)\n",
                static_cast<unsigned long long>(a.pop.seed), runs.size(), a.pop.gestures_per_session, a.pop.tof.c_str());
    std::printf("  %-12s %4s %4s %7s %7s %6s %6s %6s %6s %6s %6s %6s %4s %6s\n", "bin", "acts", "gest", "rate", "target",
                "e_d", "e_th", "el_e_d", "el_eth", "perEH", "perEL", "maxEH", ">15", "ms");
    print_bin_row(r.overall);
    std::printf("  misses by cause:");
    for (std::size_t k = 0; k < std::size(pe::kMissCauses); ++k)
      std::printf("%s %s %d", k ? "," : "", pe::kMissCauses[k], r.overall.misses[k]);
    std::printf("\n");
    std::string dim;
    for (const auto& b : r.bins) {
      if (b.dimension != dim) {
        std::printf("%s:\n", b.dimension.c_str());
        dim = b.dimension;
      }
      print_bin_row(b);
    }
    std::printf("(rate: point actions with a gesture; target: eye-hand target identified, of the gestures; e_d [m] / e_th "
                "[deg]: eye-hand ray vs the target, el_: elbow-hand; perEH / perEL: perception error against the body's "
                "true eye-hand / elbow-hand line, mean [deg]; >15: gestures with eye-hand perception > 15 deg; ms: "
                "pipeline wall time per frame)\n");
  }
  return 0;
}

}  // namespace

int pointing(int argc, char** argv) {
  const Args a = parse(argc, argv, false);
  const cp::PointingParams params = params_of(a);
  cp::PhaseHmm model = cp::PhaseHmm::load(a.model);
  if (a.population > 0) return population(a, params, model);
  std::function<void(const cp::PointingPipeline&, int, int)> dbg;
  if (!a.debug_dir.empty()) {
    std::filesystem::create_directories(a.debug_dir);
    dbg = [&](const cp::PointingPipeline& pp, int person, int frame) {
      if (person != (a.exp.scenario_file.empty() ? a.exp.first_person : 0) || frame % a.debug_every != 0) return;
      char name[64];
      std::snprintf(name, sizeof name, "/pointing_%05d.png", frame);
      pp.write_debug_png(a.debug_dir + name);
    };
  }
  const auto runs = get_runs(a, params, dbg);
  const pe::AccuracyResult r = pe::accuracy(runs, params, model);
  double ms = 0;
  long face_runs = 0;
  std::size_t frames = 0;
  for (const auto& run : runs) {
    ms += run.pipeline_ms_mean * static_cast<double>(run.frames.size());
    frames += run.frames.size();
    face_runs += run.face_detector_runs;
  }
  ms = frames ? ms / static_cast<double>(frames) : 0;
  if (!a.gestures_csv.empty()) write_gestures_csv(r, a.gestures_csv);
  const auto tail = tail_counts(r);
  if (!a.plot.empty() && !pe::write_error_plot(r, a.plot)) throw std::runtime_error("cannot write plot '" + a.plot + "'");
  if (a.json) {
    std::printf("{");
    print_ray("eye_hand", r.eye_hand, false);
    print_ray("elbow_hand", r.elbow_hand, false);
    std::printf("\"perception\": {\"eye_hand_deg\": %.3f, \"elbow_hand_deg\": %.3f}, \"gestures\": %d, "
                "\"truth_gestures\": %d, \"missed\": %d, \"head_frames_rate\": %.4f, \"pipeline_ms_mean\": %.3f, "
                "\"face_detector_runs\": %ld, \"frames\": %zu, \"tof\": \"%s\", ",
                r.eye_hand.perception_deg, r.elbow_hand.perception_deg, r.gestures, r.truth_gestures, r.missed,
                r.face_frames_rate, ms, face_runs, frames, a.exp.tof.c_str());
    const pe::StageErrors& st = r.stages;
    auto stage = [](const char* name, const pe::StageError& e, bool last) {
      std::printf("\"%s\": {\"mean_m\": %.4f, \"median_m\": %.4f, \"wrong_rate\": %.4f}%s", name, e.mean_m, e.median_m,
                  e.wrong_rate, last ? "" : ", ");
    };
    std::printf("\"tail\": {");
    for (std::size_t k = 0; k < tail.size(); ++k)
      std::printf("\"%s\": %d%s", tail[k].first.c_str(), tail[k].second, k + 1 < tail.size() ? ", " : "}, ");
    std::printf("\"stages\": {");
    stage("head_vs_eye", st.head_vs_eye, false);
    stage("head_vs_head_centre", st.head_vs_head_centre, false);
    stage("hand_vs_hand", st.hand_vs_hand, false);
    stage("hand_vs_fingertip", st.hand_vs_fingertip, false);
    stage("elbow_vs_elbow", st.elbow_vs_elbow, false);
    stage("shoulder_vs_shoulder", st.shoulder_vs_shoulder, false);
    std::printf("\"eye_hand_deg_head_only\": %.3f, \"eye_hand_deg_hand_only\": %.3f, \"elbow_hand_deg_elbow_only\": %.3f, "
                "\"eye_hand_median_deg\": %.3f, \"elbow_hand_median_deg\": %.3f}, \"persons\": %zu}\n",
                st.eye_hand_deg_head_only, st.eye_hand_deg_hand_only, st.elbow_hand_deg_elbow_only,
                r.eye_hand.perception_median_deg, r.elbow_hand.perception_median_deg, runs.size());
  } else {
    std::printf("pointing accuracy (%s ToF, %zu persons): %d of %d gestures detected (%d missed)\n", a.exp.tof.c_str(),
                runs.size(), r.gestures, r.truth_gestures, r.missed);
    std::printf("%-12s %10s %10s %14s %14s %12s %16s\n", "ray", "e_d [m]", "sd [m]", "e_theta [deg]", "sd [deg]",
                "target ok", "perception [deg]");
    const pe::RayStats* rs[2] = {&r.eye_hand, &r.elbow_hand};
    const char* nm[2] = {"eye-hand", "elbow-hand"};
    for (int k = 0; k < 2; ++k)
      std::printf("%-12s %10.3f %10.3f %14.2f %14.2f %11.1f%% %16.2f\n", nm[k], rs[k]->e_d_mean_m, rs[k]->e_d_sd_m,
                  rs[k]->e_theta_mean_deg, rs[k]->e_theta_sd_deg, 100 * rs[k]->target_rate, rs[k]->perception_deg);
    std::printf("paper Table I: eye-hand 0.43 m (0.19) / 10.1 deg (4.38); elbow-hand 0.53 m (0.28) / 12.58 deg (6.91)\n");
    std::printf("head valid in %.1f%% of frames; face detector ran %ld times; pipeline %.2f ms/frame\n",
                100 * r.face_frames_rate, face_runs, ms);
    const pe::StageErrors& st = r.stages;
    std::printf("perception per stage (gesture-averaged estimate vs simulated body; mean / median / share > 15 cm):\n");
    const std::pair<const char*, const pe::StageError*> rows[] = {
        {"head - true eye", &st.head_vs_eye},       {"head - true head centre", &st.head_vs_head_centre},
        {"hand - true hand", &st.hand_vs_hand},     {"hand - true fingertip", &st.hand_vs_fingertip},
        {"elbow - true elbow", &st.elbow_vs_elbow}, {"shoulder - true shoulder", &st.shoulder_vs_shoulder}};
    for (const auto& [n, e] : rows)
      std::printf("  %-26s %6.3f m %6.3f m %5.1f%%\n", n, e->mean_m, e->median_m, 100 * e->wrong_rate);
    std::printf("  eye-hand angle with only the head estimated %.2f deg, only the hand %.2f deg; elbow-hand with only the "
                "elbow %.2f deg; median perception eye-hand %.2f, elbow-hand %.2f deg\n",
                st.eye_hand_deg_head_only, st.eye_hand_deg_hand_only, st.elbow_hand_deg_elbow_only,
                r.eye_hand.perception_median_deg, r.elbow_hand.perception_median_deg);
    std::printf("tail (eye-hand perception > 15 deg):");
    for (const auto& [n, c] : tail) std::printf(" %s %d;", n.c_str(), c);
    std::printf("\n");
  }
  return 0;
}

int gestures(int argc, char** argv) {
  Args a = parse(argc, argv, true);
  const cp::PointingParams params = params_of(a);
  const auto runs = get_runs(a, params);
  const std::size_t half = runs.size() / 2;
  const std::vector<pe::PersonRun> train(runs.begin(), runs.begin() + static_cast<std::ptrdiff_t>(half));
  const std::vector<pe::PersonRun> test(runs.begin() + static_cast<std::ptrdiff_t>(half), runs.end());
  cp::PhaseHmm model = a.states[0] > 0 ? cp::PhaseHmm(a.states) : cp::PhaseHmm();
  model.train(pe::training_data(train, a.still_speed));
  const pe::RecognitionResult r = pe::recognition(a.on_train ? train : test, params, model);
  if (!a.gestures_csv.empty()) {
    std::FILE* f = std::fopen(a.gestures_csv.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write '" + a.gestures_csv + "'");
    std::fprintf(f, "person,gesture,outcome,truth_hold_frames,hmm_hold_frames,hmm_hold_run_max,hold_arm_frames,"
                    "hold_uncut_frames,first_hmm_hold,detection_delay,hold_posterior_max,arm_rate,cut_rate,r_m,phi_deg,"
                    "v_m_s,max_still_window\n");
    for (const auto& d : r.details)
      std::fprintf(f, "%d,%d,%s,%d,%d,%d,%d,%d,%d,%d,%.3f,%.2f,%.2f,%.3f,%.1f,%.3f,%d\n", d.person, d.truth_index,
                   d.outcome.c_str(), d.truth_hold_frames, d.hmm_hold_frames, d.hmm_hold_run_max, d.hold_arm_frames,
                   d.hold_uncut_frames, d.first_hmm_hold, d.detection_delay, d.hold_posterior_max, d.arm_rate,
                   d.cut_rate, d.r_m, d.phi_deg, d.v_m_s, d.max_still_window);
    if (std::fclose(f) != 0) throw std::runtime_error("cannot write '" + a.gestures_csv + "'");
  }
  int train_g = 0;
  for (const auto& run : train) train_g += static_cast<int>(run.gestures.size());
  if (a.json) {
    std::printf("{\"test_gestures\": %d, \"detected\": %d, \"missed\": %d, \"too_short\": %d, \"no_ray\": %d, "
                "\"false_detections\": %d, \"too_short_old\": %d, \"train_gestures\": %d, \"on_train\": %s, \"tof\": \"%s\"}\n",
                r.test_gestures, r.detected, r.missed, r.too_short, r.no_ray, r.false_detections, r.too_short_old,
                train_g, a.on_train ? "true" : "false", a.exp.tof.c_str());
  } else {
    std::printf("gesture recognition (%s ToF): trained on %zu persons (%d gestures), tested on %zu persons\n",
                a.exp.tof.c_str(), train.size(), train_g, test.size());
    std::printf("%s gestures %d: detected %d, missed %d, too short %d, hold without a reliable ray %d; false "
                "detections %d (old 'too short': %d)\n",
                a.on_train ? "training" : "test", r.test_gestures, r.detected, r.missed, r.too_short, r.no_ray,
                r.false_detections, r.too_short_old);
    std::printf("paper VI-B: 187 of 192 detected, 1 too short, 4 false detections\n");
  }
  return 0;
}

}  // namespace att::eval
