// attention-eval legs: the leg detector on held-out annotated scans (leg_tracker's
// positive_7_extracted.bag, never trained on) and on a bag without people
// (negative_2.bag, all three scanners).
//   - precision and recall at the detector's threshold, and average precision over
//     all thresholds, with a detection matching an annotation within 0.15 m and,
//     separately, within 0.3 m (one-to-one, greedy by distance);
//   - false detections per scan on the negative bag.
// Text or JSON (--json) on stdout; progress on stderr.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "config/bind/people.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/leg_evaluation.hpp"
#include "drivers/replay/annotated_scans.hpp"
#include "drivers/replay/rosbag.hpp"
#include "drivers/sim/people.hpp"
#include "drivers/sim/world.hpp"
#include "hal/geometry.hpp"
#include "tools/common/cli.hpp"
#include "tools/train/leg_labels.hpp"
#include "tools/eval/commands.hpp"

namespace att::eval {

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: attention-eval legs [--json] [--data DIR] [--model FILE] [--params YAML] [--threshold T]\n"
               "                           [--validation-bag NAME] [--negative-bag NAME]\n"
               "       attention-eval legs --scenario S [--json] [--model FILE] [--params YAML] [--threshold T]\n"
               "                           [--seconds N] [--every K] [--features-csv FILE]\n\n"
               "Precision, recall and average precision of the leg detector on the held-out annotated\n"
               "scans (match within 0.15 m and within 0.3 m), and false detections per scan on a bag\n"
               "without people.\n\n"
               "  --json                 JSON on stdout (default: text)\n"
               "  --data DIR             folder with the bags (default %s)\n"
               "  --model FILE           leg classifier (default %s)\n"
               "  --params YAML          a YAML map of leg detector parameters (keys of people.legs)\n"
               "  --threshold T          vote fraction for a detection (default: the parameter's, 0.3)\n"
               "  --validation-bag NAME  annotated bag in DIR (default positive_7_extracted.bag)\n"
               "  --negative-bag NAME    bag without people in DIR (default negative_2.bag; all LaserScan topics)\n"
               "  --label-bag NAME[:A-B]  score against the semi-automatic labels of DIR/labels/NAME.csv (attention-train\n"
               "                         annotate-legs) instead of an annotated bag: labelled legs are the annotations,\n"
               "                         candidates labelled ambiguous are left out\n"
               "  --negative-scans A-B   count only its scans A..B (time order, all topics; as attention-train legs\n"
               "                         --negative-scans: the scans a model was not trained on)\n"
               "  --features-csv FILE    also write the features of every candidate segment (CSV, with label and score)\n\n"
               "With --scenario (a YAML file or a name in config/scenarios/), the same detector on the\n"
               "simulator's low laser against the simulator's leg ground truth instead: recall over visible\n"
               "legs (the shank's cut with the scan plane, >= 3 beams on it), precision over all detections,\n"
               "match within 0.15 m / 0.3 m; per-person recall (>= 1 leg of a visible person found).\n"
               "  --seconds N            simulated seconds (default: the scenario's duration)\n"
               "  --every K              score every K-th scan of the 40 Hz laser (default 4)\n"
               "  --laser-height M       mount the low laser M above the floor instead of the robot's 0.24 m\n"
               "                         (a diagnostic: the real training recordings' scanner height is unknown)\n"
               "  --own-beams            a leg is visible only with >= 3 beams nearer to it than to any other\n"
               "                         leg (default: >= 3 beams within its radius + 3 cm, whoever they hit)\n"
               "The JSON/text output breaks the visible legs down by cause (detected, rejected candidate,\n"
               "merged with the other leg / another person / the room, too few points, no point) and range.\n",
               ATT_LEGS_DATA_DIR, ATT_LEGS_MODEL);
}

/// Annotated legs in a segment at least this wide are "two legs in one segment"
/// (attention-train legs' default --two-leg-width).
constexpr double kTwoLegMinWidth_m = 0.25;

struct Match {
  core::people::PrPoint at;
  double ap = 0;
  double candidate_recall = 0;  ///< recall if every segment were a detection (upper bound)
};

/// Precision / recall at the threshold, AP and the candidates' recall at both match
/// distances of the issue (0.15 m and 0.3 m), keyed as the JSON output names them.
std::map<std::string, Match> match_table(const std::vector<core::people::ScoredFrame>& scored, double threshold) {
  std::map<std::string, Match> res;
  for (double d : {0.15, 0.3}) {
    Match m;
    m.at = core::people::evaluate_at(scored, threshold, d);
    m.ap = core::people::precision_recall_curve(scored, d).average_precision;
    m.candidate_recall = core::people::evaluate_at(scored, -1.0, d).recall;
    res[d < 0.2 ? "match_0.15m" : "match_0.3m"] = m;
  }
  return res;
}

/// The match table as JSON members (each followed by ", ") and as indented text lines.
void print_match_json(const std::map<std::string, Match>& res) {
  for (const auto& [k, m] : res)
    std::printf("\"%s\": {\"precision\": %.4f, \"recall\": %.4f, \"ap\": %.4f, \"tp\": %ld, \"fp\": %ld, \"fn\": %ld, "
                "\"candidate_recall\": %.4f}, ",
                k.c_str(), m.at.precision, m.at.recall, m.ap, m.at.tp, m.at.fp, m.at.fn, m.candidate_recall);
}
void print_match_text(const std::map<std::string, Match>& res) {
  for (const auto& [k, m] : res)
    std::printf("  %-12s precision %.3f  recall %.3f  AP %.3f  (tp %ld, fp %ld, fn %ld; segment recall %.3f)\n",
                k.c_str(), m.at.precision, m.at.recall, m.ap, m.at.tp, m.at.fp, m.at.fn, m.candidate_recall);
}

const char* kFeatureNames[core::people::kLegFeatureCount] = {
    "points", "std_centroid", "mean_dev_median", "jump_prev", "jump_next", "width", "linearity",
    "circularity", "radius", "boundary_length", "boundary_regularity", "mean_curvature", "mean_angular_diff",
    "range"};

void write_features_header(std::ofstream& f) {
  f << "source,label";
  for (const char* n : kFeatureNames) f << ',' << n;
  f << ",score\n";
}
void write_features(std::ofstream& f, const char* source, int label, const core::people::LegFeatures& x,
                    double score) {
  f << source << ',' << label;
  for (float v : x) f << ',' << v;
  f << ',' << score << '\n';
}

std::string find_scenario(const std::string& s) {
  for (const std::string& p : {s, "config/scenarios/" + s + ".yaml", std::string(ATT_LEGS_SCENARIOS) + "/" + s + ".yaml"}) {
    std::ifstream f(p);
    if (f) return p;
  }
  throw std::runtime_error("scenario '" + s + "' not found (a file, or a name in config/scenarios/)");
}

/// Where the scan plane at height h cuts a leg's shank (knee-ankle segment), in the laser
/// frame; nullopt if the shank does not cross that height.
std::optional<Eigen::Vector2d> shank_cut(const sim::BodyPose& b, int leg, double h,
                                         const Eigen::Isometry3d& laser_T_world) {
  const Eigen::Vector3d& a = b.knee[static_cast<std::size_t>(leg)];
  const Eigen::Vector3d& c = b.ankle[static_cast<std::size_t>(leg)];
  if ((a.z() - h) * (c.z() - h) > 0) return std::nullopt;
  const double u = (h - a.z()) / (c.z() - a.z());
  return (laser_T_world * Eigen::Vector3d(a + u * (c - a))).head<2>();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct VisibleLeg {
  Eigen::Vector2d cut;
  double radius_m;  ///< shank radius + 3 cm
  int person;
  bool own_beams;  ///< >= 3 beams nearer to it than to any other leg
};

/// Why each visible leg was or was not found, by range band (< 5 m, >= 5 m).
struct Causes {
  static constexpr int kN = 8;
  static constexpr const char* kNames[kN] = {"detected", "rejected", "merged_other_leg", "merged_other_person",
                                             "merged_room", "too_wide", "too_few_points", "no_reference_point"};
  std::array<std::array<long, kN>, 2> n{};
  // Scores of rejected candidates (for the report).
};

/// Classifies every visible leg of one scan: detected (a detection within 0.15 m); a
/// candidate within 0.15 m scored below the threshold; else by the segment holding most
/// of the leg's (reference-grid) points: it is wider than max_width_m, has fewer than
/// min_points, or its centroid is > 0.15 m off because it also holds points of the
/// person's other leg / another person's leg / the room; or no reference point lies on
/// the leg at all (lost in resampling or occluded).
void classify_misses(const core::people::LegDetectorParams& p, const hal::LaserScan& scan,
                     const std::vector<VisibleLeg>& vis, const std::vector<Eigen::Vector2d>& all_legs,
                     const std::vector<int>& all_person, const std::vector<core::people::LegCandidate>& cands,
                     const std::vector<double>& scores, Causes& causes) {
  thread_local core::people::ScanPoints pts;
  thread_local std::vector<core::people::Segment> segs;
  core::people::scan_to_reference_points(scan, pts, p.max_range_m);
  core::people::segment_points(pts, p.segment_jump_m, segs);
  for (const auto& v : vis) {
    const int band = v.cut.norm() < 5.0 ? 0 : 1;
    int cause = -1;
    bool cand_near = false;
    int shared = -1;  // a candidate within 0.15 m that is nearer to another leg: one segment for both
    for (std::size_t i = 0; i < cands.size(); ++i) {
      const double dv = (cands[i].centroid_m - v.cut).norm();
      if (dv >= 0.15) continue;
      std::size_t nearest = 0;
      for (std::size_t o = 1; o < all_legs.size(); ++o)
        if ((cands[i].centroid_m - all_legs[o]).norm() < (cands[i].centroid_m - all_legs[nearest]).norm()) nearest = o;
      if ((all_legs[nearest] - v.cut).norm() > 1e-9) {
        shared = all_person[nearest] == v.person ? 2 : 3;
        continue;
      }
      cand_near = true;
      if (scores[i] >= p.confidence_threshold) cause = 0;
    }
    if (cause < 0 && cand_near) cause = 1;
    if (cause < 0 && shared >= 0) cause = shared;
    if (cause < 0) {
      // The segment with most of this leg's points.
      std::size_t best = segs.size();
      long best_n = 0;
      for (std::size_t k = 0; k < segs.size(); ++k) {
        long n = 0;
        for (std::uint32_t i = segs[k].begin; i < segs[k].end; ++i) n += (pts.xy[i] - v.cut).norm() < v.radius_m ? 1 : 0;
        if (n > best_n) {
          best_n = n;
          best = k;
        }
      }
      if (best == segs.size()) {
        cause = 7;
      } else {
        const auto& sg = segs[best];
        if (static_cast<int>(sg.size()) < p.min_points) {
          cause = 6;
        } else if ((pts.xy[sg.end - 1] - pts.xy[sg.begin]).norm() > p.max_width_m) {
          cause = 5;
        } else {
          // Which other thing do the segment's other points belong to?
          bool other_leg = false, other_person = false, room = false;
          for (std::uint32_t i = sg.begin; i < sg.end; ++i) {
            if ((pts.xy[i] - v.cut).norm() < v.radius_m) continue;
            bool leg = false;
            for (std::size_t o = 0; o < all_legs.size(); ++o) {
              if ((pts.xy[i] - all_legs[o]).norm() >= 0.13) continue;
              leg = true;
              (all_person[o] == v.person ? other_leg : other_person) = true;
            }
            room = room || !leg;
          }
          cause = room ? 4 : other_person ? 3 : other_leg ? 2 : 4;
        }
      }
    }
    causes.n[static_cast<std::size_t>(band)][static_cast<std::size_t>(cause)] += 1;
  }
}

void print_causes_json(const Causes& c) {
  for (int b = 0; b < 2; ++b) {
    std::printf("%s\"%s\": {", b ? ", " : "", b ? "range_ge_5m" : "range_lt_5m");
    for (int k = 0; k < Causes::kN; ++k)
      std::printf("%s\"%s\": %ld", k ? ", " : "", Causes::kNames[k], c.n[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)]);
    std::printf("}");
  }
}
void print_causes_text(const Causes& c) {
  for (int b = 0; b < 2; ++b) {
    std::printf("  visible legs %s:", b ? ">= 5 m" : "< 5 m ");
    for (int k = 0; k < Causes::kN; ++k)
      std::printf(" %s %ld", Causes::kNames[k], c.n[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)]);
    std::printf("\n");
  }
}

/// Why each annotated leg of a real scan was or was not found, by range band (< 2 m,
/// 2-4 m, >= 4 m). Not found: no reference point within 0.12 m of it (occluded or out of
/// range; "invalid_beams" if a NaN / inf / out-of-limits beam lies on it); else by the
/// segment holding its nearest point: fewer than min_points, wider than max_width_m,
/// shared with another annotated leg (one segment for both legs), holding the first or
/// last point of the scan (cut by the scan's edge), a centroid more than 0.15 m off (a
/// wide segment: coat, skirt, a leg merged with something), a detection there that was
/// matched to another leg, or scored below the threshold.
struct RealCauses {
  static constexpr int kN = 11;
  static constexpr const char* kNames[kN] = {"detected", "rejected", "shared_segment", "centroid_off", "scan_edge",
                                             "too_wide", "too_few_points", "no_point", "invalid_beams",
                                             "matched_other_leg", "person_found"};
  static constexpr const char* kBands[3] = {"range_lt_2m", "range_2_4m", "range_ge_4m"};
  std::array<std::array<long, kN>, 3> n{};
  long persons = 0, persons_found = 0;
};

void classify_real(const core::people::LegDetectorParams& p, const hal::LaserScan& scan,
                   const std::vector<Eigen::Vector2d>& ann, const std::vector<Eigen::Vector2d>& cand_m,
                   const std::vector<double>& scores, RealCauses& causes) {
  thread_local core::people::ScanPoints pts;
  thread_local std::vector<core::people::Segment> segs;
  core::people::scan_to_reference_points(scan, pts, p.max_range_m);
  core::people::segment_points(pts, p.segment_jump_m, segs);
  std::vector<std::size_t> seg_of(pts.size(), 0);
  for (std::size_t k = 0; k < segs.size(); ++k)
    for (std::uint32_t i = segs[k].begin; i < segs[k].end; ++i) seg_of[i] = k;
  std::vector<Eigen::Vector2d> det;
  for (std::size_t i = 0; i < cand_m.size(); ++i)
    if (scores[i] >= p.confidence_threshold) det.push_back(cand_m[i]);
  std::vector<char> matched(ann.size(), 0);
  for (const auto& [i, j] : core::people::greedy_match(det, ann, 0.15)) matched[static_cast<std::size_t>(j)] = 1;
  // nearest reference point of each annotation
  std::vector<long> near(ann.size(), -1);
  for (std::size_t a = 0; a < ann.size(); ++a) {
    double best = 0.12;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = (pts.xy[i] - ann[a]).norm();
      if (d < best) {
        best = d;
        near[a] = static_cast<long>(i);
      }
    }
  }
  for (std::size_t a = 0; a < ann.size(); ++a) {
    const double r = ann[a].norm();
    const int band = r < 2.0 ? 0 : r < 4.0 ? 1 : 2;
    int cause = 0;
    if (!matched[a]) {
      if (near[a] < 0) {
        // beams on the leg's bearing (+-0.1 m) that carry no valid range
        cause = 7;
        const double b = std::atan2(ann[a].y(), ann[a].x()), w = std::atan2(0.1, std::max(r, 0.1));
        for (std::size_t i = 0; i < scan.ranges_m.size(); ++i)
          if (std::abs(scan.angle(i) - b) <= w && !scan.valid(i)) cause = 8;
      } else {
        const std::size_t k = seg_of[static_cast<std::size_t>(near[a])];
        const auto& sg = segs[k];
        bool shared = false;
        for (std::size_t o = 0; o < ann.size(); ++o)
          shared = shared || (o != a && near[o] >= 0 && seg_of[static_cast<std::size_t>(near[o])] == k);
        Eigen::Vector2d c = Eigen::Vector2d::Zero();
        for (std::uint32_t i = sg.begin; i < sg.end; ++i) c += pts.xy[i];
        c /= static_cast<double>(sg.size());
        if (static_cast<int>(sg.size()) < p.min_points) {
          cause = 6;
        } else if ((pts.xy[sg.end - 1] - pts.xy[sg.begin]).norm() > p.max_width_m) {
          cause = 5;
        } else if (shared) {
          cause = 2;
        } else if (sg.begin == 0 || sg.end == pts.size()) {
          cause = 4;
        } else if ((c - ann[a]).norm() > 0.15) {
          cause = 3;
        } else {
          bool above = false;
          for (const auto& x : det) above = above || (x - c).norm() < 1e-6;
          cause = above ? 9 : 1;
        }
      }
    }
    causes.n[static_cast<std::size_t>(band)][static_cast<std::size_t>(cause)] += 1;
  }
  // persons: annotated legs within 0.6 m paired greedily, as track-bag's derived ground truth
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < ann.size(); ++a)
    for (std::size_t b = a + 1; b < ann.size(); ++b)
      if ((ann[a] - ann[b]).norm() <= 0.6) pairs.emplace_back((ann[a] - ann[b]).norm(), a, b);
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> used(ann.size(), 0);
  auto found_near = [&](const Eigen::Vector2d& q, double d) {
    for (const auto& x : det)
      if ((x - q).norm() <= d) return true;
    return false;
  };
  for (const auto& [d, a, b] : pairs) {
    if (used[a] || used[b]) continue;
    used[a] = used[b] = 1;
    ++causes.persons;
    const bool f = found_near(ann[a], 0.15) || found_near(ann[b], 0.15) || found_near(0.5 * (ann[a] + ann[b]), 0.3);
    causes.persons_found += f ? 1 : 0;
  }
  for (std::size_t a = 0; a < ann.size(); ++a)
    if (!used[a]) {
      ++causes.persons;
      causes.persons_found += found_near(ann[a], 0.15) ? 1 : 0;
    }
}

void print_real_causes_json(const RealCauses& c) {
  std::printf("\"causes\": {");
  for (int b = 0; b < 3; ++b) {
    std::printf("%s\"%s\": {", b ? ", " : "", RealCauses::kBands[b]);
    for (int k = 0; k + 1 < RealCauses::kN; ++k)
      std::printf("%s\"%s\": %ld", k ? ", " : "", RealCauses::kNames[k],
                  c.n[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)]);
    std::printf("}");
  }
  std::printf("}, \"persons\": %ld, \"person_recall\": %.4f, ", c.persons,
              c.persons ? static_cast<double>(c.persons_found) / static_cast<double>(c.persons) : 0.0);
}
void print_real_causes_text(const RealCauses& c) {
  for (int b = 0; b < 3; ++b) {
    std::printf("  annotated legs %-11s:", RealCauses::kBands[b]);
    for (int k = 0; k + 1 < RealCauses::kN; ++k)
      std::printf(" %s %ld", RealCauses::kNames[k], c.n[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)]);
    std::printf("\n");
  }
  std::printf("  persons (legs paired within 0.6 m) with a detection on them: %.3f of %ld\n",
              c.persons ? static_cast<double>(c.persons_found) / static_cast<double>(c.persons) : 0.0, c.persons);
}

/// The real-data leg model on simulated low-laser scans, scored against the simulator's
/// own leg geometry (every shank's cut with the scan plane).
int scenario_mode(const std::string& scenario, const core::people::LegDetector& det, double seconds, int every,
                  const std::string& features_csv, bool json, bool strict_visibility, double laser_height_m) {
  const std::string path = find_scenario(scenario);
  const sim::Scenario sc = sim::load_scenario(path);
  hal::RobotGeometry geo;
  if (laser_height_m > 0) geo.laser_low.xyz_m.z() = laser_height_m;
  const sim::World world(sc, geo, sim::SensorProfiles{});
  const sim::RobotTrajectory robot(sc.robot_start, sc.robot_motion);
  std::vector<sim::PersonModel> people;
  for (std::size_t i = 0; i < sc.people.size(); ++i) people.emplace_back(sc, static_cast<int>(i), robot);
  const auto& p = det.params();
  const double duration = seconds > 0 ? seconds : sc.duration_s;
  const double rate = world.sensors().laser_low.rate_hz;
  const auto n_scans = static_cast<std::size_t>(std::floor(duration * rate));
  std::ofstream fcsv;
  if (!features_csv.empty()) {
    fcsv.open(features_csv);
    if (!fcsv) throw std::runtime_error("cannot write '" + features_csv + "'");
    write_features_header(fcsv);
  }
  std::vector<core::people::ScoredFrame> scored;
  std::vector<core::people::LegCandidate> cands;
  hal::LaserScan scan;
  long visible_legs = 0, person_scans = 0, persons_found = 0, hidden_legs = 0, visible_other_def = 0;
  Causes causes;
  double h_used = 0;
  std::vector<std::vector<double>> leg_features(core::people::kLegFeatureCount);
  tools::Progress prog("scoring " + sc.name, n_scans);
  for (std::size_t k = 0; k < n_scans; k += static_cast<std::size_t>(std::max(1, every))) {
    const double s = static_cast<double>(k) / rate;
    const hal::Time t = world.stamp_at(s);
    world.render_laser(t, 0, k, scan);
    const Eigen::Isometry3d world_T_laser = world.base_pose(t) * geo.laser_low.transform();
    const Eigen::Isometry3d laser_T_world = world_T_laser.inverse();
    const double h = world_T_laser.translation().z();
    h_used = h;
    // Scan points in the laser frame (for visibility).
    std::vector<Eigen::Vector2d> pts;
    for (std::size_t i = 0; i < scan.ranges_m.size(); ++i)
      if (scan.valid(i)) {
        const double a = scan.angle(i);
        pts.emplace_back(scan.ranges_m[i] * std::cos(a), scan.ranges_m[i] * std::sin(a));
      }
    core::people::ScoredFrame f;
    std::vector<Eigen::Vector2d> all_legs;
    std::vector<double> all_radii;
    std::vector<int> all_person;
    for (const auto& pm : people) {
      const sim::BodyPose b = pm.pose(s);
      if (!b.present) continue;
      for (int leg = 0; leg < 2; ++leg) {
        const auto at = shank_cut(b, leg, h, laser_T_world);
        if (!at) continue;
        all_legs.push_back(*at);
        all_radii.push_back(pm.dims().shank_radius + 0.03);
        all_person.push_back(pm.id());
      }
    }
    std::vector<VisibleLeg> vis;
    for (std::size_t j = 0; j < all_legs.size(); ++j) {
      // hits: beams within radius + 3 cm of the cut (the original definition); own: those
      // of them not nearer (relative to its radius) to another leg's cut, so a leg hidden
      // behind its neighbour does not count the neighbour's beams.
      int hits = 0, own = 0;
      for (const auto& q : pts) {
        const double dq = (q - all_legs[j]).norm();
        if (dq >= all_radii[j]) continue;
        ++hits;
        bool other = false;
        for (std::size_t o = 0; o < all_legs.size(); ++o)
          other = other || (o != j && (q - all_legs[o]).norm() - all_radii[o] < dq - all_radii[j]);
        own += other ? 0 : 1;
      }
      const bool visible = strict_visibility ? own >= 3 : hits >= 3;
      if (visible) {
        f.annotations_m.push_back(all_legs[j]);
        vis.push_back({all_legs[j], all_radii[j], all_person[j], own >= 3});
        ++visible_legs;
      } else {
        ++hidden_legs;
      }
      visible_other_def += (strict_visibility ? hits >= 3 : own >= 3) ? 1 : 0;
    }
    {
      std::vector<int> seen;
      for (const auto& v : vis)
        if (std::find(seen.begin(), seen.end(), v.person) == seen.end()) seen.push_back(v.person);
      person_scans += static_cast<long>(seen.size());
    }
    core::people::extract_leg_candidates(p, scan, cands);
    for (const auto& c : cands) f.candidates_m.push_back(c.centroid_m);
    det.score(cands, f.scores);
    const std::vector<double>& cand_scores = f.scores;
    for (std::size_t i = 0; i < cands.size(); ++i) {
      double dmin = 1e9;
      for (const auto& l : f.annotations_m) dmin = std::min(dmin, (cands[i].centroid_m - l).norm());
      int label = dmin < 0.15 ? 1 : 0;
      for (const auto& l : all_legs) label = label == 0 && (cands[i].centroid_m - l).norm() < 0.3 ? -1 : label;
      if (fcsv) write_features(fcsv, "sim", label, cands[i].features, cand_scores[i]);
      if (label == 1)
        for (int j = 0; j < core::people::kLegFeatureCount; ++j)
          leg_features[static_cast<std::size_t>(j)].push_back(cands[i].features[static_cast<std::size_t>(j)]);
    }
    classify_misses(p, scan, vis, all_legs, all_person, cands, cand_scores, causes);
    // Persons with at least one leg detected (within 0.15 m of one of their legs).
    for (const auto& pm : people) {
      const sim::BodyPose b = pm.pose(s);
      if (!b.present) continue;
      bool vis = false, found = false;
      for (int leg = 0; leg < 2; ++leg) {
        const auto at = shank_cut(b, leg, h, laser_T_world);
        if (!at) continue;
        const Eigen::Vector2d cut = *at;
        for (const auto& l : f.annotations_m) vis = vis || (l - cut).norm() < 1e-9;
        for (std::size_t i = 0; i < cands.size(); ++i)
          found = found || (f.scores[i] >= p.confidence_threshold && (cands[i].centroid_m - cut).norm() < 0.15);
      }
      if (vis && found) ++persons_found;
    }
    scored.push_back(std::move(f));
    prog.update(k + 1);
  }
  prog.done();
  const std::map<std::string, Match> res = match_table(scored, p.confidence_threshold);
  const double person_recall = person_scans ? static_cast<double>(persons_found) / static_cast<double>(person_scans) : 0;
  if (json) {
    std::printf("{");
    print_match_json(res);
    std::printf("\"person_recall\": %.4f, \"scenario\": \"%s\", \"scans\": %zu, \"visible_legs\": %ld, "
                "\"hidden_legs\": %ld, \"visible_person_scans\": %ld, \"threshold\": %.3f, \"leg_feature_medians\": {",
                person_recall, sc.name.c_str(), scored.size(), visible_legs, hidden_legs, person_scans,
                p.confidence_threshold);
    for (int j = 0; j < core::people::kLegFeatureCount; ++j)
      std::printf("%s\"%s\": %.4f", j ? ", " : "", kFeatureNames[j], median(leg_features[static_cast<std::size_t>(j)]));
    std::printf("}, \"laser_height_m\": %.3f, \"visibility\": \"%s\", \"visible_legs_other_definition\": %ld, \"causes\": {",
                h_used, strict_visibility ? "own_beams" : "beams_within_radius", visible_other_def);
    print_causes_json(causes);
    std::printf("}}\n");
  } else {
    std::printf("leg detector on scenario %s (%zu scans, %ld visible legs, %ld hidden), threshold %.2f\n",
                sc.name.c_str(), scored.size(), visible_legs, hidden_legs, p.confidence_threshold);
    print_match_text(res);
    std::printf("  persons with >= 1 leg found: %.3f of %ld visible (scan, person) pairs\n", person_recall, person_scans);
    std::printf("  visibility: %s (%ld legs visible by the other definition)\n",
                strict_visibility ? "own beams" : "beams within radius", visible_other_def);
    print_causes_text(causes);
    std::printf("  median features of simulated leg segments:");
    for (int j = 0; j < core::people::kLegFeatureCount; ++j)
      std::printf(" %s=%.4g", kFeatureNames[j], median(leg_features[static_cast<std::size_t>(j)]));
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int legs(int argc, char** argv) {
  std::string data = ATT_LEGS_DATA_DIR, model = ATT_LEGS_MODEL, params_file;
  std::string val_bag = "positive_7_extracted.bag", neg_bag = "negative_2.bag";
  std::string scenario, features_csv;
  bool json = false, strict_visibility = false;
  double threshold = -1, seconds = 0, laser_height = 0;
  int every = 4;
  long neg_first = 0, neg_last = -1;
  std::string label_bag;
  for (tools::ArgCursor args(argc, argv); args.next();) {
    const std::string& a = args.option();
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--data") {
      data = args.value();
    } else if (a == "--model") {
      model = args.value();
    } else if (a == "--params") {
      params_file = args.value();
    } else if (a == "--threshold") {
      threshold = args.real();
    } else if (a == "--validation-bag") {
      val_bag = args.value();
    } else if (a == "--negative-bag") {
      neg_bag = args.value();
    } else if (a == "--label-bag") {
      label_bag = args.value();
    } else if (a == "--negative-scans") {
      std::tie(neg_first, neg_last) = args.range();
    } else if (a == "--scenario") {
      scenario = args.value();
    } else if (a == "--seconds") {
      seconds = args.real();
    } else if (a == "--every") {
      every = args.integer();
    } else if (a == "--laser-height") {
      laser_height = args.real();
    } else if (a == "--own-beams") {
      strict_visibility = true;
    } else if (a == "--features-csv") {
      features_csv = args.value();
    } else {
      std::fprintf(stderr, "attention-eval legs: error: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  core::people::LegDetectorParams p;
  if (!params_file.empty()) {
    config::Reader r(config::load_yaml_file(params_file), params_file);
    config::read(r, p);
    r.finish();
  }
  if (threshold >= 0) p.confidence_threshold = threshold;
  const core::people::LegDetector det(p, model);
  if (!scenario.empty()) return scenario_mode(scenario, det, seconds, every, features_csv, json, strict_visibility, laser_height);
  std::ofstream fcsv;
  if (!features_csv.empty()) {
    fcsv.open(features_csv);
    if (!fcsv) throw std::runtime_error("cannot write '" + features_csv + "'");
    write_features_header(fcsv);
  }

  // Held-out annotated scans: score every candidate once, then sweep thresholds.
  std::vector<drivers::replay::AnnotatedScan> frames;
  std::vector<std::vector<Eigen::Vector2d>> ambiguous;  // per frame (labelled recordings only)
  if (label_bag.empty()) {
    frames = drivers::replay::load_annotated_scans(data + "/" + val_bag);
  } else {
    const tools::LabelledBag lb = tools::load_labelled_bag(data, label_bag);
    val_bag = lb.name + " (semi-automatic labels)";
    for (std::size_t k = 0; k < lb.scans.size(); ++k) {
      if (!lb.used(k)) continue;
      frames.push_back({lb.scans[k], {}});
      ambiguous.emplace_back();
      for (const auto& [pos_m, l] : lb.rows[k]) (l > 0 ? frames.back().annotations_m : ambiguous.back()).push_back(pos_m);
    }
  }
  std::vector<core::people::ScoredFrame> scored(frames.size());
  std::vector<core::people::LegCandidate> cands;
  std::vector<core::people::LegVotes> votes;
  RealCauses causes;
  long two_leg_detections = 0, two_leg_labels = 0;
  long annotations = 0;
  double detect_s = 0;
  tools::Progress prog("scoring " + val_bag, frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    core::people::extract_leg_candidates(p, frames[k].scan, cands);
    if (!ambiguous.empty())  // the labelled recordings' ambiguous segments are neither legs nor not
      cands.erase(std::remove_if(cands.begin(), cands.end(),
                                 [&](const core::people::LegCandidate& c) {
                                   for (const auto& a : ambiguous[k])
                                     if ((a - c.centroid_m).norm() < 0.01) return true;
                                   return false;
                                 }),
                  cands.end());
    auto& f = scored[k];
    for (const auto& c : cands) f.candidates_m.push_back(c.centroid_m);
    det.votes(cands, votes);
    for (const auto& v : votes) {
      f.scores.push_back(v.person());
      two_leg_detections += v.person() >= p.confidence_threshold && v.is_two_legs() ? 1 : 0;
    }
    f.annotations_m = frames[k].annotations_m;
    classify_real(p, frames[k].scan, f.annotations_m, f.candidates_m, f.scores, causes);
    std::vector<double> widths;
    for (const auto& c : cands) widths.push_back(c.width_m);
    const auto labels =
        core::people::label_two_leg_segments(f.candidates_m, widths, f.annotations_m, 0.15, 0.3, kTwoLegMinWidth_m);
    for (int l : labels) two_leg_labels += l == 2 ? 1 : 0;
    if (fcsv)
      for (std::size_t i = 0; i < cands.size(); ++i) write_features(fcsv, "real", labels[i], cands[i].features, f.scores[i]);
    annotations += static_cast<long>(f.annotations_m.size());
    const auto t0 = std::chrono::steady_clock::now();
    (void)det.detect(frames[k].scan);
    detect_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    prog.update(k + 1);
  }
  prog.done();
  const std::map<std::string, Match> res = match_table(scored, p.confidence_threshold);

  // No people at all: every detection is false.
  std::map<std::string, std::pair<long, long>> per_topic;  // topic -> (scans, detections)
  std::vector<double> neg_scores;                          // every candidate's score
  {
    drivers::replay::BagReader bag(data + "/" + neg_bag);
    std::vector<std::string> topics;
    for (const auto& c : bag.connections())
      if (drivers::replay::is_laser_scan_type(c.type)) topics.push_back(c.topic);
    const auto msgs = bag.messages(topics);
    std::vector<std::uint8_t> buf;
    drivers::replay::RosLaserScan rs;
    hal::LaserScan s;
    tools::Progress np("negatives " + neg_bag, msgs.size());
    for (std::size_t k = 0; k < msgs.size(); ++k) {
      if (static_cast<long>(k) < neg_first || (neg_last >= 0 && static_cast<long>(k) > neg_last)) continue;
      bag.read(msgs[k], buf);
      drivers::replay::deserialize(buf.data(), buf.size(), rs);
      drivers::replay::to_hal(rs, s);
      auto& e = per_topic[bag.connection(msgs[k]).topic];
      e.first += 1;
      // detect() = these candidates' scores against the threshold
      core::people::extract_leg_candidates(p, s, cands);
      std::vector<double> ns;
      det.score(cands, ns);
      for (double v : ns) {
        e.second += v >= p.confidence_threshold ? 1 : 0;
        neg_scores.push_back(v);
      }
      np.update(k + 1);
    }
    np.done();
  }
  long neg_scans = 0, neg_det = 0;
  for (const auto& [t, e] : per_topic) {
    neg_scans += e.first;
    neg_det += e.second;
  }
  const double fps = neg_scans ? static_cast<double>(neg_det) / static_cast<double>(neg_scans) : 0.0;
  // The operating points: precision / recall (0.15 m) and false detections per negative
  // scan at thresholds 0.05-0.95, and the most recall at precision >= 0.9.
  struct OpPoint {
    double t, precision, recall, fps;
  };
  std::vector<OpPoint> ops;
  for (int i = 1; i <= 19; ++i) {
    const double t = i / 20.0;  // exactly the vote fractions k / 30 that equal it (0.3 = 9 / 30)
    const auto pr = core::people::evaluate_at(scored, t, 0.15);
    const auto fp = std::count_if(neg_scores.begin(), neg_scores.end(), [&](double v) { return v >= t; });
    ops.push_back({t, pr.precision, pr.recall, neg_scans ? static_cast<double>(fp) / static_cast<double>(neg_scans) : 0.0});
  }
  core::people::PrPoint at_p90;
  for (const auto& q : core::people::precision_recall_curve(scored, 0.15).points)
    if (q.precision >= 0.9 && q.recall > at_p90.recall) at_p90 = q;
  const double us_per_scan = frames.empty() ? 0.0 : 1e6 * detect_s / static_cast<double>(frames.size());

  if (json) {
    std::printf("{");
    print_match_json(res);
    print_real_causes_json(causes);
    std::printf("\"negatives\": {\"false_per_scan\": %.4f, \"scans\": %ld, \"false_detections\": %ld, \"per_topic\": {",
                fps, neg_scans, neg_det);
    bool first = true;
    for (const auto& [t, e] : per_topic) {
      std::printf("%s\"%s\": %.4f", first ? "" : ", ", t.c_str(),
                  e.first ? static_cast<double>(e.second) / static_cast<double>(e.first) : 0.0);
      first = false;
    }
    std::printf("}}, \"operating_points\": [");
    for (std::size_t i = 0; i < ops.size(); ++i)
      std::printf("%s{\"threshold\": %.2f, \"precision\": %.4f, \"recall\": %.4f, \"false_per_scan\": %.4f}", i ? ", " : "",
                  ops[i].t, ops[i].precision, ops[i].recall, ops[i].fps);
    std::printf("], \"best_recall_at_precision_0.9\": {\"threshold\": %.4f, \"precision\": %.4f, \"recall\": %.4f}",
                at_p90.threshold, at_p90.precision, at_p90.recall);
    std::printf(", \"validation\": {\"bag\": \"%s\", \"scans\": %zu, \"annotations\": %ld}, \"threshold\": %.3f, "
                "\"model\": \"%s\", \"two_leg_class\": %s, \"two_leg_detections\": %ld, "
                "\"two_leg_labels\": %ld, \"detect_us_per_scan\": %.1f}\n",
                val_bag.c_str(), frames.size(), annotations, p.confidence_threshold, model.c_str(),
                det.has_two_leg_class() ? "true" : "false", two_leg_detections, two_leg_labels, us_per_scan);
  } else {
    std::printf("leg detector on %s (%zu scans, %ld annotated legs), threshold %.2f, model %s\n", val_bag.c_str(),
                frames.size(), annotations, p.confidence_threshold, model.c_str());
    print_match_text(res);
    print_real_causes_text(causes);
    std::printf("  two-leg class: %s; %ld detections reported as a whole person's legs (%ld annotated legs in a "
                "segment >= %.2f m wide)\n",
                det.has_two_leg_class() ? "yes" : "no", two_leg_detections, two_leg_labels, kTwoLegMinWidth_m);
    std::printf("negatives %s: %.3f false detections per scan (%ld in %ld scans)\n", neg_bag.c_str(), fps, neg_det,
                neg_scans);
    for (const auto& [t, e] : per_topic)
      std::printf("  %-12s %.3f per scan (%ld scans)\n", t.c_str(),
                  e.first ? static_cast<double>(e.second) / static_cast<double>(e.first) : 0.0, e.first);
    std::printf("operating points (threshold: precision / recall at 0.15 m, false detections per negative scan):\n");
    for (const auto& q : ops) std::printf("  %.2f: %.3f / %.3f, %.3f\n", q.t, q.precision, q.recall, q.fps);
    std::printf("most recall at precision >= 0.9: %.3f (threshold %.3f, precision %.3f)\n", at_p90.recall,
                at_p90.threshold, at_p90.precision);
    std::printf("detection time %.1f us per scan (768 beams)\n", us_per_scan);
  }
  return 0;
}

}  // namespace att::eval
