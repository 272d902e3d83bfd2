// End-to-end on the simulator: a short scenario (one person, three gestures, no human
// pointing error) through the ToF pipeline; the detector finds the hold phases and the
// right targets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "tools/bench_pointing/experiment.hpp"
#include "tools/bench_pointing/population.hpp"

namespace att::pointing_eval {
namespace {

// The hand-run diagnostics below: the experiment's person PERSON (env, default 0) and
// seed SEED (env, default the experiment's).
struct DiagnosticRun {
  ExperimentOptions o;
  int person = 0;
  sim::Scenario sc;
};
DiagnosticRun diagnostic_run() {
  DiagnosticRun d;
  d.o.verbose = false;
  const char* pe = std::getenv("PERSON");
  d.person = pe ? std::atoi(pe) : 0;
  d.o.persons = d.person + 1;
  if (std::getenv("SEED")) d.o.seed = std::strtoull(std::getenv("SEED"), nullptr, 10);
  d.sc = make_scenario(d.o, d.person);
  return d;
}

TEST(PointingSim, TracksHeadAndSegmentsBodyInShortScenario) {
  ExperimentOptions o;
  o.persons = 1;
  o.gestures_per_person = 3;
  o.seed = 7;
  o.verbose = false;
  sim::Scenario sc = make_scenario(o, 0);
  sc.people[0].pointing_error_deg = 0.0;
  const cp::PointingParams params;
  int body_frames = 0, frames = 0, plausible_abdomen = 0;
  const PersonRun run = run_scenario(sc, o, params, 0, [&](const cp::PointingPipeline& pp, int, const FrameRecord&) {
    ++frames;
    if (pp.last().body_ok && pp.body().body_points > 1000) ++body_frames;
    const float d = pp.body().abdomen_diameter_m;
    if (d > 0.2f && d < 0.6f) ++plausible_abdomen;
  });
  ASSERT_EQ(run.gestures.size(), 3u);  // the ground truth's point actions were indexed
  int head_frames = 0;
  for (const auto& f : run.frames) {
    head_frames += f.head_valid ? 1 : 0;
  }
  EXPECT_GT(head_frames, static_cast<int>(0.9 * run.frames.size())) << "face found and head tracked";
  EXPECT_GT(body_frames, static_cast<int>(0.8 * frames)) << "body grown from the head";
  EXPECT_GT(plausible_abdomen, static_cast<int>(0.8 * frames));
  // Hold-phase detection and target identification on the simulator are measured by
  // attention-eval (docs/eval/pointing.md); they are not yet reliable enough to assert
  // here (arms crossing in front of the simulated chest are not separated).
}

}  // namespace
}  // namespace att::pointing_eval

namespace att::pointing_eval {
namespace {
// Diagnostics, run by hand: --gtest_also_run_disabled_tests --gtest_filter=*Dump*
TEST(PointingSim, DISABLED_DumpDebugViews) {
  ExperimentOptions o;
  o.persons = 1;
  o.gestures_per_person = 3;
  o.seed = 7;
  o.verbose = false;
  sim::Scenario sc = make_scenario(o, 0);
  sc.people[0].pointing_error_deg = 0.0;
  const cp::PointingParams params;
  const PersonRun run = run_scenario(sc, o, params, 0, [](const cp::PointingPipeline& pp, int f, const FrameRecord&) {
    const auto& l = pp.last();
    std::printf("%4d head=%d face=%d stale=%d body=%d pts=%d arms=%zu arm=%d r=%.2f phi=%.0f v=%.2f phase=%s abd=%.2f\n", f,
                l.head.valid, l.head.from_face, l.head.stale, l.body_ok, pp.body().body_points, pp.body().arms.size(),
                l.arm_ok, l.features.r_m, l.features.phi_rad * 57.3, l.features.v_m_s, cp::to_string(l.phase),
                pp.body().abdomen_diameter_m);
    if (f % 20 == 0) pp.write_debug_png("/tmp/pdbg/sim_" + std::to_string(f) + ".png");
  });
  for (std::size_t k = 0; k < run.frames.size(); k += 10)
    std::printf("truth %zu %s target %d\n", k, sim::to_string(run.frames[k].truth), run.frames[k].truth_target);
}

// Diagnostics, run by hand: per hold frame the estimated head / hand / elbow against the
// simulated body (odom, metres); debug views of frames with a hand error > 15 cm to
// /tmp/pdbg. PERSON env var selects the experiment's person (default 0).
TEST(PointingSim, DISABLED_DumpStageErrors) {
  const DiagnosticRun d = diagnostic_run();
  const ExperimentOptions& o = d.o;
  const int person = d.person;
  const sim::Scenario& sc = d.sc;
  const cp::PointingParams params;
  int written = 0;
  run_scenario(sc, o, params, person, [&](const cp::PointingPipeline& pp, int f, const FrameRecord& r) {
    if (std::getenv("STOP_AT") && f > std::atoi(std::getenv("STOP_AT"))) std::exit(0);
    if (std::getenv("ONLY") && f != std::atoi(std::getenv("ONLY"))) return;
    if (r.truth != sim::GesturePhase::kHold) return;
    const auto& ob = r.obs;
    if (!ob.features.valid) {
      std::printf("%5d target %d NO ARM arms=%zu body=%d head=%d stale=%d bodyok=%d\n", f, r.truth_target, pp.body().arms.size(), pp.body().body_points, pp.last().head.valid, pp.last().head.stale, pp.last().body_ok);
      if (written < 60 && f % 10 == 0) {
        pp.write_debug_png("/tmp/pdbg/p" + std::to_string(person) + "_noarm_" + std::to_string(f) + ".png");
        ++written;
      }
      return;
    }
    const Eigen::Vector3d dh = ob.head_m - r.eye, dd = ob.hand_m - r.hand, de = ob.elbow_m - r.elbow, ds = ob.shoulder_m - r.shoulder;
    std::printf("%5d target %d head-eye (%.2f %.2f %.2f) hand (%.2f %.2f %.2f) |%.2f| elbow |%.2f| shoulder |%.2f| arms=%zu\n", f,
                r.truth_target, dh.x(), dh.y(), dh.z(), dd.x(), dd.y(), dd.z(), dd.norm(), de.norm(), ds.norm(),
                pp.body().arms.size());
    if ((dd.norm() > 0.15 || de.norm() > 0.15) && written < 40 && f % 3 == 0) {
      pp.write_debug_png("/tmp/pdbg/p" + std::to_string(person) + "_" + std::to_string(f) + ".png");
      ++written;
    }
  });
}

// Diagnostics, run by hand: every arm segment found, per frame (PERSON, STOP_AT, EVERY
// env vars): phase truth, hand and shoulder relative to the head centroid in odom (z up),
// cost span, points; debug views of every EVERY-th frame to /tmp/pdbg.
TEST(PointingSim, DISABLED_DumpArms) {
  const DiagnosticRun d = diagnostic_run();
  const ExperimentOptions& o = d.o;
  const int person = d.person;
  const sim::Scenario& sc = d.sc;
  const cp::PointingParams params;
  const int every = std::getenv("EVERY") ? std::atoi(std::getenv("EVERY")) : 0;
  const int from = std::getenv("FROM") ? std::atoi(std::getenv("FROM")) : 0;
  run_scenario(sc, o, params, person, [&](const cp::PointingPipeline& pp, int f, const FrameRecord& r) {
    if (std::getenv("STOP_AT") && f > std::atoi(std::getenv("STOP_AT"))) std::exit(0);
    if (f < from) return;
    const auto& T = pp.last().odom_T_optical;
    const Eigen::Vector3d head = T * pp.last().head.centroid.cast<double>();
    std::printf("%5d %-5s above=%d arm=%d nb=%zu head=%d stale=%d face=%d body=%d", f, sim::to_string(r.truth), pp.body().above_head_points, pp.last().arm_ok,
                pp.body().arms.size(), pp.last().head.valid, pp.last().head.stale, pp.last().head.from_face,
                pp.last().body_ok ? pp.body().body_points : -1);
    for (std::size_t k = 0; k < pp.body().arms.size(); ++k) {
      const auto& a = pp.body().arms[k];
      const Eigen::Vector3d h = T * a.hand.cast<double>() - head, s = T * a.shoulder.cast<double>() - head;
      std::printf(" | %s hand(%.2f %.2f %.2f) sh(%.2f %.2f %.2f) span %.2f n %d phi %.0f", static_cast<int>(k) == pp.body().pointing_arm ? "*" : "",
                  h.x(), h.y(), h.z(), s.x(), s.y(), s.z(), a.max_cost_m - a.min_cost_m, a.points, a.phi_rad * 57.3);
    }
    const Eigen::Vector3d th = r.hand - head;
    std::printf(" || true hand(%.2f %.2f %.2f)\n", th.x(), th.y(), th.z());
    if (every > 0 && f % every == 0) pp.write_debug_png("/tmp/pdbg/a" + std::to_string(person) + "_" + std::to_string(f) + ".png");
  });
}

// Diagnostics, run by hand: RUNS=<cache from attention-eval --save-runs>: trains on the
// first half, and per test gesture not detected prints the hold's arm share, mean
// features and the largest hold posterior.
TEST(PointingSim, DISABLED_ListMissedGestures) {
  const char* path = std::getenv("RUNS");
  ASSERT_NE(path, nullptr);
  const auto runs = load_runs(path);
  const std::size_t half = runs.size() / 2;
  cp::PhaseHmm model;
  model.train(training_data(std::vector<PersonRun>(runs.begin(), runs.begin() + static_cast<std::ptrdiff_t>(half))));
  const cp::PointingParams params;
  for (std::size_t q = half; q < runs.size(); ++q) {
    const auto& run = runs[q];
    cp::GestureDetector det(params.phase, params.target, model);
    std::vector<double> post(run.frames.size());
    std::vector<int> det_at;
    for (std::size_t k = 0; k < run.frames.size(); ++k) {
      if (det.update(run.frames[k].obs, run.targets)) det_at.push_back(static_cast<int>(k));
      post[k] = det.posterior()[static_cast<std::size_t>(cp::Phase::kHold)];
    }
    for (const auto& g : run.gestures) {
      bool found = false;
      for (int k : det_at) found = found || (k >= g.begin && k < g.end + 15);
      if (found) continue;
      int valid = 0;
      double r = 0, phi = 0, v = 0, pmax = 0;
      for (int k = g.hold_begin; k < g.hold_end; ++k) {
        const auto& f = run.frames[static_cast<std::size_t>(k)].obs.features;
        pmax = std::max(pmax, post[static_cast<std::size_t>(k)]);
        if (!f.valid) continue;
        ++valid;
        r += f.r_m;
        phi += f.phi_rad;
        v += f.v_m_s;
      }
      const double n = std::max(1, valid);
      std::printf("%s target %d frames %d-%d hold %d-%d arm %d/%d r %.2f phi %.0f v %.2f max hold post %.2f\n",
                  run.name.c_str(), g.target, g.begin, g.end, g.hold_begin, g.hold_end, valid, g.hold_end - g.hold_begin,
                  r / n, phi / n * 57.3, v / n, pmax);
    }
  }
  for (int s = 0; s < model.state_count(); ++s)
    std::printf("state %d %s r %.2f phi %.0f v %.2f no-arm %.2f\n", s, cp::to_string(model.phase_of_state(s)),
                model.means()(s, 0), model.means()(s, 1) * 57.3, model.means()(s, 2), model.no_arm_probability()(s));
}

TEST(PointingRuns, SaveLoadRoundTrip) {
  PersonRun r;
  r.person = 3;
  r.name = "person3";
  r.face_detector_runs = 7;
  r.pipeline_ms_mean = 1.5;
  r.targets.push_back({"t00_0", Eigen::Vector3d(1, 2, 0)});
  for (int k = 0; k < 50; ++k) {
    FrameRecord f;
    f.t_s = k / 30.0;
    f.obs.features.valid = k % 3 != 0;
    f.obs.features.r_m = 0.01 * k;
    f.obs.hand_m = Eigen::Vector3d(k, -k, 0.5);
    f.truth = k >= 10 && k < 40 ? (k < 20 ? sim::GesturePhase::kPreparation : sim::GesturePhase::kHold) : sim::GesturePhase::kNone;
    f.truth_target = f.truth == sim::GesturePhase::kNone ? -1 : 0;
    f.fingertip = Eigen::Vector3d(0, 0, k);
    f.obs.hand_at_border = k % 5 == 0;
    f.obs.hand_cut = k % 7 == 0;
    f.obs.arm_border_points = k;
    f.fingertip_in_view = k % 2 == 0;
    r.frames.push_back(f);
  }
  const std::string path = ::testing::TempDir() + "/pointing_runs_test.bin";
  save_runs(path, {r, r});
  const auto back = load_runs(path);
  std::remove(path.c_str());
  ASSERT_EQ(back.size(), 2u);
  const PersonRun& b = back[1];
  EXPECT_EQ(b.name, "person3");
  EXPECT_EQ(b.face_detector_runs, 7);
  ASSERT_EQ(b.frames.size(), 50u);
  EXPECT_EQ(b.frames[4].obs.features.valid, true);
  EXPECT_EQ(b.frames[3].obs.features.valid, false);
  EXPECT_DOUBLE_EQ(b.frames[7].obs.features.r_m, 0.07);
  EXPECT_EQ(b.frames[7].obs.hand_m, Eigen::Vector3d(7, -7, 0.5));
  EXPECT_EQ(b.frames[25].truth, sim::GesturePhase::kHold);
  EXPECT_EQ(b.frames[49].fingertip.z(), 49);
  EXPECT_TRUE(b.frames[10].obs.hand_at_border);
  EXPECT_FALSE(b.frames[11].obs.hand_at_border);
  EXPECT_TRUE(b.frames[14].obs.hand_cut);
  EXPECT_FALSE(b.frames[15].obs.hand_cut);
  EXPECT_EQ(b.frames[13].obs.arm_border_points, 13);
  EXPECT_FALSE(b.frames[13].fingertip_in_view);
  EXPECT_TRUE(b.frames[13].hand_in_view);
  ASSERT_EQ(b.gestures.size(), 1u);  // re-indexed from the per-frame truth
  EXPECT_EQ(b.gestures[0].hold_begin, 20);
  EXPECT_EQ(b.gestures[0].end, 40);
  EXPECT_THROW(load_runs("/nonexistent/runs.bin"), std::runtime_error);
}

// The simulated human points with the arm stretched out along the eye-target line, also at
// targets to the side and across the body (the simulator's arm solver put the hand 5 cm in
// front of the eye for those before).
// The training labels follow what the arm does: the still frames at the start of a
// labelled preparation become rest, those at its end hold (and the mirror image for the
// retraction); 0 keeps the simulator's labels. Synthetic record, no simulation.
TEST(PointingRuns, TrainingLabelsFollowTheHandMotion) {
  PersonRun run;
  const sim::GesturePhase seq[] = {sim::GesturePhase::kNone, sim::GesturePhase::kPreparation,
                                   sim::GesturePhase::kHold, sim::GesturePhase::kRetraction, sim::GesturePhase::kNone};
  const int len[] = {10, 20, 20, 20, 10};
  int t = 0;
  for (int p = 0; p < 5; ++p)
    for (int k = 0; k < len[p]; ++k, ++t) {
      FrameRecord f;
      f.t_s = t / 30.0;
      f.truth = seq[p];
      // Hand still for the first and last 5 frames of the preparation and the retraction,
      // 0.03 m per frame (0.9 m/s) in between.
      double x = 0;
      const int up0 = 15, up1 = 25, down0 = 55, down1 = 65;
      if (t >= up0) x = 0.03 * (std::min(t, up1) - up0);
      if (t >= down0) x -= 0.03 * (std::min(t, down1) - down0);
      f.hand = Eigen::Vector3d(x, 0, 1);
      run.frames.push_back(f);
    }
  const auto sim_labels = training_data({run}, 0.0);
  const auto labels = training_data({run});
  ASSERT_EQ(labels.size(), 1u);
  ASSERT_EQ(labels[0].labels.size(), run.frames.size());
  EXPECT_EQ(sim_labels[0].labels[12], cp::Phase::kPreparation);
  EXPECT_EQ(labels[0].labels[12], cp::Phase::kRest);         // arm still hanging
  EXPECT_EQ(labels[0].labels[20], cp::Phase::kPreparation);  // arm moving
  EXPECT_EQ(labels[0].labels[27], cp::Phase::kHold);         // arm already at the hold pose
  EXPECT_EQ(sim_labels[0].labels[27], cp::Phase::kPreparation);
  EXPECT_EQ(labels[0].labels[52], cp::Phase::kHold);         // retraction not yet moving
  EXPECT_EQ(labels[0].labels[60], cp::Phase::kRetraction);
  EXPECT_EQ(labels[0].labels[67], cp::Phase::kRest);         // arm back down
  EXPECT_EQ(sim_labels[0].labels[67], cp::Phase::kRetraction);
}

TEST(PointingSim, SimulatedPointingArmIsExtendedForSidewaysTargets) {
  ExperimentOptions o;
  o.persons = 1;
  o.gestures_per_person = 1;
  o.verbose = false;
  for (const Eigen::Vector3d& target : {Eigen::Vector3d(2.1, 1.5, 1.2), Eigen::Vector3d(2.1, -1.5, 1.2), Eigen::Vector3d(2.6, 1.5, 0.8),
                                        Eigen::Vector3d(2.6, -1.5, 0.8), Eigen::Vector3d(2.5, 1.2, 1.8)}) {
    sim::Scenario sc = make_scenario(o, 0);
    sc.targets = {{"side", target}};
    sc.people[0].pointing_error_deg = 0;
    sc.people[0].script[1].target = "side";
    sim::World w(sc, hal::RobotGeometry{}, sensors_for("sr4000"));
    int hold = 0;
    for (double t = 0; t < 7; t += 0.1) {
      for (const auto& p : w.ground_truth(w.stamp_at(t)).persons) {
        if (p.phase != sim::GesturePhase::kHold) continue;
        ++hold;
        EXPECT_GT((p.fingertip_m - p.eye_m).norm(), 0.35) << "t " << t << " target y " << target.y();
      }
    }
    EXPECT_GT(hold, 5);
  }
}
// The population (issue 15): draws within the documented ranges, deterministic in
// (seed, session), the person and the targets inside the room, every target a point action.
TEST(PointingPopulation, DrawsStayInTheirRangesAndAreDeterministic) {
  PopulationOptions o;
  o.seed = 3;
  int left = 0, dark = 0, far = 0, off = 0;
  for (int i = 0; i < 60; ++i) {
    SessionDraw d, d2;
    const sim::Scenario sc = make_population_scenario(o, i, &d);
    const sim::Scenario sc2 = make_population_scenario(o, i, &d2);
    EXPECT_EQ(d.distance_m, d2.distance_m);
    EXPECT_EQ(sc.targets.size(), sc2.targets.size());
    EXPECT_GE(d.distance_m, 1.0);
    EXPECT_LE(d.distance_m, 4.0);
    EXPECT_LE(std::abs(d.off_axis_deg), 35.0);
    EXPECT_LE(std::abs(d.facing_deg), 30.0);
    EXPECT_GE(d.height_m, 1.45);
    EXPECT_LE(d.height_m, 2.0);
    EXPECT_GE(d.girth, 0.7);
    EXPECT_LE(d.girth, 1.5);
    EXPECT_GE(d.reflectivity, 0.15);
    EXPECT_LE(d.reflectivity, 0.8);
    EXPECT_GE(std::min(d.room_x_m, d.room_y_m), 3.0);
    EXPECT_NEAR(d.position_m.norm(), d.distance_m, 1e-9);
    ASSERT_EQ(sc.people.size(), 1u);
    EXPECT_EQ(sc.people[0].height_m, d.height_m);
    EXPECT_EQ(sc.people[0].right_handed, d.right_handed);
    ASSERT_EQ(static_cast<int>(sc.targets.size()), o.gestures_per_session) << "session " << i;
    int points = 0;
    for (const auto& a : sc.people[0].script) points += a.kind == sim::Action::Kind::kPoint ? 1 : 0;
    EXPECT_EQ(points, o.gestures_per_session);
    for (const auto& t : sc.targets) {
      EXPECT_GE(t.position_m.z(), 0.0);
      EXPECT_LE(t.position_m.z(), 2.2);
      EXPECT_GE((t.position_m.head<2>() - d.position_m).norm(), 0.7 - 1e-9);
      EXPECT_GE(t.position_m.head<2>().norm(), 0.8);
    }
    EXPECT_GE(sc.room.boxes.size(), 4u + 1u) << "walls and furniture";
    left += d.right_handed ? 0 : 1;
    dark += d.reflectivity < 0.3 ? 1 : 0;
    far += d.distance_m > 3.5 ? 1 : 0;
    off += std::abs(d.off_axis_deg) > 25 ? 1 : 0;
  }
  // Every bin is populated (60 sessions).
  EXPECT_GT(left, 15);
  EXPECT_GT(dark, 5);
  EXPECT_GT(far, 3);
  EXPECT_GT(off, 5);
  PopulationOptions o2 = o;
  o2.seed = 4;
  SessionDraw a, b;
  (void)make_population_scenario(o, 0, &a);
  (void)make_population_scenario(o2, 0, &b);
  EXPECT_NE(a.distance_m, b.distance_m) << "other seed, other population";
}

// Scoring: a run whose name is not the session of the given seed is refused (a cache from
// another seed must not be scored against this seed's draws).
TEST(PointingPopulation, ScoringRefusesRunsOfAnotherSeed) {
  PopulationOptions o;
  o.seed = 5;
  PersonRun r;
  r.person = 0;
  r.name = "pop6_0";
  EXPECT_THROW((void)population_accuracy(o, {r}, cp::PointingParams{}, cp::PhaseHmm::default_model()),
               std::invalid_argument);
  r.name = "pop5_0";
  const PopulationResult res = population_accuracy(o, {r}, cp::PointingParams{}, cp::PhaseHmm::default_model());
  EXPECT_EQ(res.overall.actions, 0);
}

}  // namespace
}  // namespace att::pointing_eval

namespace att::pointing_eval {
namespace {

// The per-miss cause column of `attention-eval pointing --population` (docs/eval/pointing.md):
// the first cause that applies, in the order head, arm, cut, HMM, rules.
TEST(PointingPopulation, MissCauseFollowsTheHoldRecord) {
  PopulationGesture g;
  g.hold_head_rate = 1.0;
  g.hold_arm_rate = 1.0;
  g.hold_cut_rate = 0.0;
  g.hold_posterior_max = 0.9;
  EXPECT_STREQ(miss_cause(g), "rules");
  g.hold_posterior_max = 0.3;
  EXPECT_STREQ(miss_cause(g), "HMM");
  g.hold_cut_rate = 0.8;
  EXPECT_STREQ(miss_cause(g), "cut");
  g.hold_arm_rate = 0.2;
  EXPECT_STREQ(miss_cause(g), "no arm");
  g.hold_head_rate = 0.4;
  EXPECT_STREQ(miss_cause(g), "no head");
  g.detected = true;
  EXPECT_STREQ(miss_cause(g), "");
}

}  // namespace
}  // namespace att::pointing_eval
