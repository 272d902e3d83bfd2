// The verifier on simulated 640x480 colour frames (drivers/sim: articulated people with
// real face photos, furniture, walls) at known poses: faces of people facing the robot
// verify their track, backs of heads, furniture and walls never verify anything, with
// Haar and LBP frontal cascades, and the upper-body cue is measured on the same frames.
// DISABLED_Figures prints the figures of docs/eval/verify.md (recall, CPU per frame):
//   verify_verifier_sim_test --gtest_also_run_disabled_tests --gtest_filter='*Figures*'
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <unistd.h>

#include "core/verify/verifier.hpp"
#include "drivers/sim/world.hpp"

using namespace att;
using att::core::people::Track;
using att::core::people::Tracks;
using att::core::verify::Verification;
using att::core::verify::Verifier;
using att::core::verify::VerifierParams;

namespace {

const std::string kLbp = "/usr/share/opencv4/lbpcascades/";

struct Person {
  double x, y, yaw;  // world, the robot sits at the origin facing +x
  std::string face;
};

struct Frame {
  hal::ColourImage image;
  Eigen::Isometry3d base_T_optical;
  Tracks tracks;               // persons first (ids 1..n), then furniture (100) and wall (101)
  std::vector<bool> facing;    // per person: faces the robot
};

// Persons + a cupboard-sized box at (2.2, -1.2) + a wall at x = 5; camera aimed at the
// first person's head.
Frame render(const std::vector<Person>& people, std::uint64_t seq = 1) {
  static int n = 0;
  const auto dir = std::filesystem::temp_directory_path() / "att_verify_sim_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / ("s" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".yaml");
  {
    std::ofstream y(path);
    y << "name: v\nroom:\n  walls:\n    - {from_m: [5, -4], to_m: [5, 4]}\n"
         "  boxes:\n    - {name: cupboard, centre_m: [2.2, -1.2, 0.8], size_m: [0.5, 0.5, 1.6]}\npeople:\n";
    for (const auto& p : people)
      y << "  - {height_m: 1.72, face: '" << p.face << "', start_m: [" << p.x << ", " << p.y
        << "], start_yaw_rad: " << p.yaw << "}\n";
  }
  sim::World w(sim::load_scenario(path.string()), hal::RobotGeometry{}, sim::SensorProfiles{});
  std::filesystem::remove(path);
  const hal::Time t = w.stamp_at(0.5);
  const auto truth = w.ground_truth(t);
  const Eigen::Isometry3d base_T_world = w.base_pose(t).inverse();
  const Eigen::Vector3d h = base_T_world * truth.persons.at(0).head_m;
  const Eigen::Vector3d neck = w.geometry().base_to_head({0, 0, 0}).translation();
  const std::array<double, 3> q{0.0, std::atan2(h.y() - neck.y(), h.x() - neck.x()),
                                -std::atan2(h.z() - neck.z(), (h - neck).head<2>().norm())};
  Frame f;
  w.render_colour(t, q, seq, f.image);
  f.base_T_optical = w.geometry().base_to_colour_optical(q);
  std::uint32_t id = 1;
  for (std::size_t i = 0; i < people.size(); ++i) {
    Track tr;
    tr.id = id++;
    tr.position_base_m = (base_T_world * truth.persons.at(i).position_m).head<2>();
    f.tracks.push_back(tr);
    f.facing.push_back(std::abs(std::remainder(people[i].yaw - std::atan2(-people[i].y, -people[i].x), 2 * M_PI)) < 0.5);
  }
  Track box;
  box.id = 100;
  box.position_base_m = (base_T_world * Eigen::Vector3d(2.2, -1.2, 0)).head<2>();
  f.tracks.push_back(box);
  Track wall;
  wall.id = 101;
  wall.position_base_m = (base_T_world * Eigen::Vector3d(4.95, 0.8, 0)).head<2>();
  f.tracks.push_back(wall);
  return f;
}

double facing_yaw(double x, double y) { return std::atan2(-y, -x); }

VerifierParams all_tracks(VerifierParams p = {}) {
  p.max_tracks_per_frame = 0;
  p.reverify_interval_s = 0;
  return p;
}

bool verified(const std::vector<Verification>& out, std::uint32_t id, bool faces_only = false) {
  for (const auto& v : out)
    if (v.track_id == id && (!faces_only || v.cue != Verification::Cue::kUpperBody)) return true;
  return false;
}

double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

}  // namespace

TEST(VerifierSim, FacingPeopleVerifyTheirTrackWithLbpAndHaarNothingElseVerifies) {
  int lbp_hits = 0;
  for (const char* face : {"astronaut", "grace_hopper"}) {
    for (double d : {1.5, 2.5}) {
      const Frame f = render({{d, 0.2, facing_yaw(d, 0.2), face}, {d + 0.8, -0.5, 0.0, "astronaut"}});  // 2nd: back
      for (int lbp = 0; lbp < 2; ++lbp) {
        VerifierParams p = all_tracks();
        p.upper_body_detector = "none";
        // 0: the default (LBP frontal, one pass per search: within two searches, i.e.
        // both halves of the head band); 1: the Haar frontal cascade, all passes at once
        if (lbp == 1) {
          p.frontal_cascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
          p.min_neighbors = 3;
          p.split_passes = false;
        }
        Verifier v(p);
        hal::ColourImage im = f.image;
        auto out = v.process(im, f.base_T_optical, f.tracks);
        if (lbp == 0 && !verified(out, 1)) {
          im.header.stamp += std::chrono::milliseconds(33);
          const auto again = v.process(im, f.base_T_optical, f.tracks);
          out.insert(out.end(), again.begin(), again.end());
        }
        const auto& st = v.last_stats();
        lbp_hits += lbp && verified(out, 1);
        EXPECT_TRUE(lbp || verified(out, 1)) << face << " at " << d << " m, lbp " << lbp << ": " << st.faces << " faces, "
                                      << st.faces_unmatched << " unmatched, " << st.faces_rejected_position
                                      << " rejected by position, " << st.faces_rejected_scale << " by scale";
        if (std::getenv("ATT_VERIFY_DUMP")) {
          cv::Mat m(f.image.intrinsics.height, f.image.intrinsics.width, CV_8UC3,
                    const_cast<std::uint8_t*>(f.image.bgr.data()));
          cv::imwrite(std::string(std::getenv("ATT_VERIFY_DUMP")) + "/" + face + std::to_string(d) + ".png", m);
        }
        EXPECT_FALSE(verified(out, 2)) << "back of a head, " << face << " at " << d << " m, lbp " << lbp;
        EXPECT_FALSE(verified(out, 100)) << "furniture";
        EXPECT_FALSE(verified(out, 101)) << "wall";
        for (const auto& x : out)
          if (x.track_id == 1) {
            EXPECT_NEAR(x.face_height_m, 1.6, 0.15) << face << " at " << d;
          }
      }
    }
  }
  EXPECT_GE(lbp_hits, 3) << "Haar frontal cascade, of 4";
}

TEST(VerifierSim, UpperBodyDetectorsNeverVerifyFurnitureOrWalls) {
  const Frame f = render({{2.0, 0.0, facing_yaw(2.0, 0.0), "astronaut"}, {3.0, 0.9, 0.0, "grace_hopper"}});
  for (const char* ub : {"haar", "hog"}) {
    VerifierParams p = all_tracks();
    p.upper_body_detector = ub;
    p.profile_cascade = "";
    Verifier v(p);
    const auto out = v.process(f.image, f.base_T_optical, f.tracks);
    EXPECT_FALSE(verified(out, 100)) << ub;
    EXPECT_FALSE(verified(out, 101)) << ub;
  }
}

// The one false verification of docs/eval/verify.md (Haar frontal, all passes, the
// previous search window): a 22 px "face" on the sleeve of a person facing away at
// 2.7 m, on the line of sight to a wall track at 4.95 m (0.01 m from the ray, so the
// wall was the match, and 22 px is a standard head at 4.95 m: both checks passed). The
// ray meets the person's body first (0.18 m from their track, at 1.29 m height): with
// the occlusion rule the face is matched to the person and check 1 rejects it.
TEST(VerifierSim, FaceOnABodyInFrontOfAWallTrackDoesNotVerifyTheWall) {
  const Frame f = render({{2.0, -0.6, facing_yaw(2.0, -0.6), "astronaut"}, {2.7, 0.6, 0.0, "astronaut"}}, 3);
  VerifierParams p = all_tracks(VerifierParams::exhaustive());
  p.profile_face_px = 34.3;  // the profile window this case was found with (32 px at 0.7 x head)
  p.body_radius_m = 0;  // the rule off: the false verification is there (the test is not vacuous)
  {
    Verifier v(p);
    const auto out = v.process(f.image, f.base_T_optical, f.tracks);
    EXPECT_TRUE(verified(out, 101)) << "the sleeve detection no longer occurs; find another case";
    EXPECT_TRUE(verified(out, 1));
  }
  p.body_radius_m = VerifierParams{}.body_radius_m;
  Verifier v(p);
  const auto out = v.process(f.image, f.base_T_optical, f.tracks);
  EXPECT_FALSE(verified(out, 101)) << "wall";
  EXPECT_FALSE(verified(out, 2)) << "back of the person";
  EXPECT_TRUE(verified(out, 1)) << "the facing person";
  EXPECT_GE(v.last_stats().faces_rematched_occluded, 1);
}


// Figures for docs/eval/verify.md (not a pass/fail test: run explicitly).
TEST(VerifierSim, DISABLED_Figures) {
  struct Cfg {
    std::string name;
    VerifierParams p;
    int searches;  // searches of every track per frame (stamps 33 ms apart); verifications are pooled
  };
  const std::string lbp = kLbp + "lbpcascade_frontalface.xml";
  std::vector<Cfg> cfgs;
  cfgs.push_back({"previous default (haar, all passes)", all_tracks(VerifierParams::exhaustive()), 1});
  {
    VerifierParams p = all_tracks(VerifierParams::exhaustive());
    p.body_radius_m = 0;
    cfgs.push_back({"previous default, no occlusion rule", p, 1});
  }
  {
    VerifierParams p = all_tracks();
    p.split_passes = false;
    cfgs.push_back({"default cascades, all passes, 1 search", p, 1});
  }
  cfgs.push_back({"default (split), 1st search", all_tracks(), 1});
  cfgs.push_back({"default (split), 2 searches", all_tracks(), 2});
  cfgs.push_back({"default (split), 6 searches (1 cycle)", all_tracks(), 6});
  cfgs.push_back({"default (split), 12 searches (2 cycles)", all_tracks(), 12});
  {
    VerifierParams p = all_tracks(VerifierParams::exhaustive());
    p.face_search = "frame";
    cfgs.push_back({"haar frame", p, 1});
    p.frontal_cascade = lbp;
    cfgs.push_back({"lbp frame", p, 1});
  }
  for (const char* ub : {"haar", "hog"}) {
    VerifierParams p = all_tracks();
    p.split_passes = false;
    p.upper_body_detector = ub;
    p.profile_cascade = "";
    cfgs.push_back({std::string("upper ") + ub + " (no profile)", p, 1});
  }
  std::vector<Frame> frames;
  for (const char* face : {"astronaut", "grace_hopper"})
    for (double d : {1.2, 2.0, 3.0, 4.0})
      for (double y : {-0.6, 0.3})
        frames.push_back(render({{d, y, facing_yaw(d, y), face}, {d + 0.7, y > 0 ? -0.6 : 0.6, 0.0, "astronaut"}},
                                frames.size() + 1));
  if (const char* dump = std::getenv("ATT_VERIFY_DUMP")) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const auto& im = frames[i].image;
      cv::Mat m(im.intrinsics.height, im.intrinsics.width, CV_8UC3, const_cast<std::uint8_t*>(im.bgr.data()));
      cv::imwrite(std::string(dump) + "/frame" + std::to_string(i) + ".png", m);
    }
  }
  if (const char* only = std::getenv("ATT_VERIFY_ONLY")) {  // debugging aid: one configuration
    const std::string o = only;
    std::erase_if(cfgs, [&](const Cfg& c) { return c.name.find(o) == std::string::npos; });
  }
  for (const auto& c : cfgs) {
    Verifier v(c.p);
    int hits = 0, profile_hits = 0, wrong = 0, upper = 0, upper_wrong = 0;
    std::vector<double> ms;
    for (const auto& f : frames) {
      hal::ColourImage im = f.image;
      std::vector<Verification> out;
      for (int k = 0; k < c.searches; ++k) {
        im.header.stamp += std::chrono::milliseconds(33);
        const double t0 = cpu_ms();
        const auto o = v.process(im, f.base_T_optical, f.tracks);
        ms.push_back(cpu_ms() - t0);
        out.insert(out.end(), o.begin(), o.end());
      }
      hits += verified(out, 1, true);
      for (const auto& x : out)
        if (x.track_id == 1 && x.cue != Verification::Cue::kUpperBody) {
          profile_hits += x.cue == Verification::Cue::kProfileFace;
          break;
        }
      std::vector<std::uint32_t> wrong_ids;
      for (const auto& x : out) {
        if (x.cue == Verification::Cue::kUpperBody) {
          upper += x.track_id == 1 || x.track_id == 2;
          upper_wrong += x.track_id >= 100;
        } else if (x.track_id != 1 && std::find(wrong_ids.begin(), wrong_ids.end(), x.track_id) == wrong_ids.end()) {
          wrong_ids.push_back(x.track_id);
          ++wrong;
          std::printf("WRONG %s: frame %zu track %u cue %s box %d,%d %dx%d ratio %.2f\n", c.name.c_str(),
                      static_cast<std::size_t>(&f - frames.data()), x.track_id, core::verify::to_string(x.cue), x.box.x,
                      x.box.y, x.box.width, x.box.height, x.scale_ratio);
        }
        if (x.cue == Verification::Cue::kUpperBody && x.track_id >= 100)
          std::printf("WRONG %s: frame %zu track %u upper body box %d,%d %dx%d\n", c.name.c_str(),
                      static_cast<std::size_t>(&f - frames.data()), x.track_id, x.box.x, x.box.y, x.box.width,
                      x.box.height);
      }
    }
    std::sort(ms.begin(), ms.end());
    std::printf("FIGURE %-40s faces verified %2d/%zu (%d first by a profile pass), other tracks face-verified %d, "
                "upper bodies %d of %zu persons (%d on furniture/wall), CPU median %.1f ms per search of all 4 tracks\n",
                c.name.c_str(), hits, frames.size(), profile_hits, wrong, upper, 2 * frames.size(), upper_wrong,
                ms[ms.size() / 2]);
  }
  // default params (bounded) on a 30 Hz stream of each frame (10 frames per scene)
  for (const bool prev : {false, true}) {
    const VerifierParams p = prev ? VerifierParams::exhaustive() : VerifierParams{};
    Verifier v(p);
    std::vector<double> ms;
    for (const auto& f0 : frames) {
      hal::ColourImage im = f0.image;
      for (int k = 0; k < 10; ++k) {
        im.header.stamp += std::chrono::milliseconds(33);
        const double t0 = cpu_ms();
        v.process(im, f0.base_T_optical, f0.tracks);
        ms.push_back(cpu_ms() - t0);
      }
    }
    std::sort(ms.begin(), ms.end());
    double mean = 0;
    for (double x : ms) mean += x / static_cast<double>(ms.size());
    std::printf("FIGURE bounded stream %s: CPU per frame median %.2f ms, 90%% %.2f ms, max %.2f ms, mean %.2f ms\n",
                prev ? "previous default" : "default", ms[ms.size() / 2], ms[ms.size() * 9 / 10], ms.back(), mean);
  }
}
