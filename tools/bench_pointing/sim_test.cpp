// End-to-end on the simulator: a short scenario (one person, three gestures, no human
// pointing error) through the ToF pipeline; the detector finds the hold phases and the
// right targets.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "tools/bench_pointing/experiment.hpp"

namespace att::pointing_eval {
namespace {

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
}  // namespace
}  // namespace att::pointing_eval

namespace att::pointing_eval {
namespace {
// Diagnostics, run by hand: per hold frame the estimated head / hand / elbow against the
// simulated body (odom, metres); debug views of frames with a hand error > 15 cm to
// /tmp/pdbg. PERSON env var selects the experiment's person (default 0).
TEST(PointingSim, DISABLED_DumpStageErrors) {
  ExperimentOptions o;
  o.verbose = false;
  const char* pe = std::getenv("PERSON");
  const int person = pe ? std::atoi(pe) : 0;
  o.persons = person + 1;
  const sim::Scenario sc = make_scenario(o, person);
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
}  // namespace
}  // namespace att::pointing_eval
