// attention-eval track-bag / tracking (issue 4, tracking engineer).
//
// track-bag: leg detection + PersonTracker (single-laser mode) over a recorded ROS 1
//   bag or MCAP file (tools/eval/scan_input.hpp); CSV `stamp_s,id,x_m,y_m,state` per scan in the scan's frame (stamp = the scan
//   header's stamp) on stdout or --out; with --gt CSV `stamp_s,id,x_m,y_m` also CLEAR-MOT
//   at 0.75 m (Leigh et al., ICRA 2015) on stdout (text, or JSON with --json; the track
//   CSV then needs --out).
// tracking: the simulator in lockstep with the full loop (lasers -> detectors -> tracker,
//   colour -> verifier, gaze -> SimHead -> camera pose); CLEAR-MOT against ground truth,
//   time from entering the view to verification per person, non-person tracks verified.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/bind/tracking.hpp"
#include "core/gaze/gaze_scheduler.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/torso_detector.hpp"
#include "core/tracking/clear_mot.hpp"
#include "core/tracking/person_tracker.hpp"
#include "core/verify/verifier.hpp"
#include "drivers/replay/annotated_scans.hpp"
#include "drivers/replay/rosbag.hpp"
#include "tools/eval/scan_input.hpp"
#include "drivers/sim/lockstep.hpp"
#include "drivers/sim/world.hpp"
#include "hal/geometry.hpp"
#include "tools/common/cli.hpp"
#include "tools/eval/commands.hpp"

namespace att::eval {

namespace {

using core::tracking::ClearMot;
using core::tracking::ClearMotResult;
using core::tracking::MotObject;
namespace replay = drivers::replay;

std::string default_model() {
  for (const std::string& p : {std::string("config/models/legs.yaml"), std::string(ATT_TRACKING_LEG_MODEL)}) {
    std::ifstream f(p);
    if (f) return p;
  }
  return ATT_TRACKING_LEG_MODEL;
}

core::tracking::TrackerParams load_tracker_params(const std::string& file, bool single_laser) {
  core::tracking::TrackerParams p;
  p.single_laser = single_laser;
  if (!file.empty()) {
    config::Reader r(config::load_yaml_file(file), file);
    config::read(r, p);
    r.finish();
  }
  return p;
}

nlohmann::json mot_json(const ClearMotResult& r) {
  return {{"mota", r.mota},       {"motp_m", r.motp_m},   {"id_switches", r.id_switches},
          {"misses", r.misses},   {"false_positives", r.false_positives},
          {"matches", r.matches}, {"ground_truth", r.ground_truth}, {"frames", r.frames}};
}

void print_mot_text(FILE* f, const char* title, const ClearMotResult& r, double dist) {
  std::fprintf(f, "%s (CLEAR-MOT, match within %.2f m)\n", title, dist);
  std::fprintf(f, "  MOTA             %.4f\n  MOTP             %.4f m\n  identity switches %lld\n", r.mota, r.motp_m,
               static_cast<long long>(r.id_switches));
  std::fprintf(f, "  misses           %lld\n  false positives  %lld\n  matches          %lld of %lld ground-truth objects, %lld frames\n",
               static_cast<long long>(r.misses), static_cast<long long>(r.false_positives),
               static_cast<long long>(r.matches), static_cast<long long>(r.ground_truth), static_cast<long long>(r.frames));
}

// Ground truth CSV: stamp_s,id,x_m,y_m (header line optional). Keyed by microseconds.
std::map<std::int64_t, std::vector<MotObject>> load_gt(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open ground truth '" + path + "'");
  std::map<std::int64_t, std::vector<MotObject>> gt;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    if (line.find_first_of("abcdefghijklmnopqrstuvwxyz") != std::string::npos && n == 1) continue;  // header
    double s, x, y;
    long long id;
    char c1, c2, c3;
    std::istringstream is(line);
    if (!(is >> s >> c1 >> id >> c2 >> x >> c3 >> y) || c1 != ',' || c2 != ',' || c3 != ',')
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected stamp_s,id,x_m,y_m");
    gt[std::llround(s * 1e6)].push_back({id, {x, y}});
  }
  return gt;
}

// ------------------------------------------------------------------ track-bag ----

/// Ids for a derived person ground truth: each person of a frame takes the id of the
/// nearest person of the previous frame within link_m (nearest pairs first, each id
/// once); the others get new ids.
class IdLinker {
 public:
  std::vector<MotObject> link(const std::vector<Eigen::Vector2d>& people, double link_m) {
    std::vector<std::tuple<double, std::size_t, std::size_t>> links;
    for (std::size_t i = 0; i < people.size(); ++i)
      for (std::size_t j = 0; j < prev_.size(); ++j) {
        const double d = (people[i] - prev_[j].position_m).norm();
        if (d <= link_m) links.emplace_back(d, i, j);
      }
    std::sort(links.begin(), links.end());
    std::vector<std::int64_t> id(people.size(), -1);
    std::vector<char> taken(prev_.size(), 0);
    for (const auto& [d, i, j] : links) {
      if (id[i] >= 0 || taken[j]) continue;
      id[i] = prev_[j].id;
      taken[j] = 1;
    }
    std::vector<MotObject> out;
    for (std::size_t i = 0; i < people.size(); ++i) out.push_back({id[i] >= 0 ? id[i] : next_id_++, people[i]});
    prev_ = out;
    return out;
  }
  void forget() { prev_.clear(); }

 private:
  std::int64_t next_id_ = 1;
  std::vector<MotObject> prev_;
};

// Person ground truth derived from hand-annotated LEG positions (leg_tracker's
// positive_*_extracted bags, geometry_msgs/PoseArray per scan, scan frame). NOT Leigh et
// al.'s person ground truth: per scan, annotated legs are paired greedily (closest pair
// first) when within pair_m; a pair is one person at the legs' midpoint, an unpaired leg
// one person at the leg. Identities link persons scan to scan: greedy nearest within
// link_m of a person of the previous annotated scan, else a new id.
class LegGtBuilder {
 public:
  LegGtBuilder(double pair_m, double link_m) : pair_m_(pair_m), link_m_(link_m) {}
  /// A gap of more than 1 s between annotated scans (the extracted bags are cut into
  /// separate walks) starts new identities: nobody is linked across it.
  std::vector<MotObject> persons(double stamp_s, const std::vector<Eigen::Vector2d>& legs) {
    if (stamp_s - last_s_ > 1.0) ids_.forget();
    last_s_ = stamp_s;
    std::vector<Eigen::Vector2d> people;
    std::vector<char> used(legs.size(), 0);
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t a = 0; a < legs.size(); ++a)
      for (std::size_t b = a + 1; b < legs.size(); ++b) {
        const double d = (legs[a] - legs[b]).norm();
        if (d <= pair_m_) pairs.emplace_back(d, a, b);
      }
    std::sort(pairs.begin(), pairs.end());
    for (const auto& [d, a, b] : pairs) {
      if (used[a] || used[b]) continue;
      used[a] = used[b] = 1;
      people.push_back(0.5 * (legs[a] + legs[b]));
    }
    for (std::size_t a = 0; a < legs.size(); ++a)
      if (!used[a]) people.push_back(legs[a]);
    return ids_.link(people, link_m_);
  }

 private:
  double pair_m_, link_m_;
  double last_s_ = -1e18;
  IdLinker ids_;
};

// Person ground truth for a STATIONARY scanner without annotations (issue 16: walkers
// passing the robot): a beam's background is the 90th percentile of its ranges over the
// whole recording (a beam that returns nothing counts as far); a return more than
// margin_m nearer than its background is foreground (something that moved there: in
// demo_stationary_simple_environment, people). Foreground points are segmented at 0.13 m
// jumps, segments of >= 3 points whose centroids lie within 0.6 m of each other are one
// person (both legs) at the mean of their centroids, a person wider than 1 m is dropped
// (a door, a moved object); ids are linked scan to scan within 0.5 m. Not hand-made:
// a person who stands at one place for more than a tenth of the recording becomes
// background, and a moved chair would be a "person".
class ForegroundGt {
 public:
  ForegroundGt(const std::vector<hal::LaserScan>& scans, double margin_m) : margin_m_(margin_m) {
    if (scans.empty()) return;
    const std::size_t n = scans.front().ranges_m.size();
    bg_.assign(n, 0.f);
    std::vector<float> col(scans.size());
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < scans.size(); ++k) {
        const auto& sc = scans[k];
        col[k] = i < sc.ranges_m.size() && sc.valid(i) ? sc.ranges_m[i] : std::numeric_limits<float>::infinity();
      }
      const std::size_t q = col.size() * 9 / 10;
      std::nth_element(col.begin(), col.begin() + static_cast<std::ptrdiff_t>(q), col.end());
      bg_[i] = col[q];
    }
  }
  std::vector<MotObject> persons(const hal::LaserScan& sc) {
    struct Seg {
      Eigen::Vector2d c = Eigen::Vector2d::Zero(), first, last;
      int n = 0;
    };
    std::vector<Seg> segs;
    Eigen::Vector2d prev(1e9, 1e9);
    for (std::size_t i = 0; i < sc.ranges_m.size() && i < bg_.size(); ++i) {
      if (!sc.valid(i) || !(sc.ranges_m[i] < bg_[i] - margin_m_) || sc.ranges_m[i] > 8.f) continue;
      const double a = sc.angle(i);
      const Eigen::Vector2d q(sc.ranges_m[i] * std::cos(a), sc.ranges_m[i] * std::sin(a));
      if (segs.empty() || (q - prev).norm() > 0.13) segs.push_back({Eigen::Vector2d::Zero(), q, q, 0});
      segs.back().c += q;
      segs.back().last = q;
      ++segs.back().n;
      prev = q;
    }
    std::vector<Eigen::Vector2d> cs;
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> ends;
    for (auto& g : segs)
      if (g.n >= 3) {
        cs.push_back(g.c / g.n);
        ends.emplace_back(g.first, g.last);
      }
    std::vector<int> group(cs.size(), -1);
    std::vector<Eigen::Vector2d> people;
    for (std::size_t a = 0; a < cs.size(); ++a) {
      if (group[a] >= 0) continue;
      group[a] = static_cast<int>(people.size());
      Eigen::Vector2d sum = cs[a], lo = ends[a].first, hi = ends[a].second;
      int m = 1;
      for (std::size_t b = a + 1; b < cs.size(); ++b)
        if (group[b] < 0 && (cs[b] - cs[a]).norm() <= 0.6) {
          group[b] = group[a];
          sum += cs[b];
          hi = ends[b].second;
          ++m;
        }
      if ((hi - lo).norm() <= 1.0) people.push_back(sum / m);
    }
    return ids_.link(people, 0.5);
  }

 private:
  double margin_m_;
  std::vector<float> bg_;
  IdLinker ids_;
};

// Track life against a person ground truth (issue 16): is a person in view covered by a
// track (any track within the match distance, not one-to-one), how long after appearing,
// and how long are the runs of frames in which a present person has none. Ground-truth
// ids are chained: an id that appears within 1 s and the match distance of where another
// id was last seen (which is gone) continues that person, so a flickering derived
// ground truth does not count as new people.
class TrackLife {
 public:
  explicit TrackLife(double match_m) : match_m_(match_m) {}
  void add_frame(double t, const std::vector<MotObject>& gt, const std::vector<MotObject>& hyp) {
    if (frames_ > 0 && t > prev_t_) period_ = std::min(period_, t - prev_t_);
    // a gap of more than 1 s between scored scans (the extracted bags are separate walks)
    // starts a new sequence: every person's run ends, and who is there in its first scan
    // is "present at the start"
    const bool start = frames_ == 0 || t - prev_t_ > 1.0;
    if (start && frames_ > 0) {
      for (Chain& h : chains_)
        if (h.run_open) close_run(h);
      chain_of_.clear();
      for (Chain& h : chains_) h.last_t = -1e18;
    }
    ++frames_;
    for (const MotObject& g : gt) {
      auto it = chain_of_.find(g.id);
      std::size_t c;
      if (it != chain_of_.end()) {
        c = it->second;
      } else {
        c = chains_.size();
        for (std::size_t k = 0; k < chains_.size(); ++k) {
          const Chain& h = chains_[k];
          if (h.last_t < t && h.last_t >= t - 1.0 && (h.last_pos - g.position_m).norm() <= match_m_ && !h.taken_at(t)) {
            c = k;
            break;
          }
        }
        if (c == chains_.size()) {
          Chain n;
          n.first_t = t;
          n.at_start = start;
          chains_.push_back(n);
        }
        chain_of_[g.id] = c;
      }
      Chain& h = chains_[c];
      if (h.run_open && h.last_t < prev_t_ - 1e-6) close_run(h);  // absent meanwhile: that run ended
      h.seen_t = t;
      h.last_t = t;
      h.last_pos = g.position_m;
      bool covered = false;
      for (const MotObject& o : hyp) covered = covered || (o.position_m - g.position_m).norm() <= match_m_;
      ++h.frames;
      if (covered) {
        if (!h.covered_ever) h.first_cov_t = t;
        h.covered_ever = true;
        if (h.run_open) close_run(h);
      } else {
        ++h.uncovered;
        if (!h.run_open) {
          h.run_open = true;
          h.run_start = t;
        }
        h.run_last = t;
      }
    }
    prev_t_ = t;
  }
  nlohmann::json json() {
    for (Chain& h : chains_)
      if (h.run_open) close_run(h);
    std::vector<double> lat_new, lat_start;
    long never_new = 0, never_start = 0, new_late = 0, frames = 0, uncovered = 0, runs = 0;
    double longest = 0, in_long_runs = 0;
    for (const Chain& h : chains_) {
      frames += h.frames;
      uncovered += h.uncovered;
      runs += h.runs_over_1s;
      longest = std::max(longest, h.longest);
      in_long_runs += h.in_long_runs;
      if (h.frames < 3) continue;  // a person in 1-2 annotated scans: no appearance to time
      if (h.covered_ever) {
        const double l = h.first_cov_t - h.first_t;
        (h.at_start ? lat_start : lat_new).push_back(l);
        new_late += !h.at_start && l > 0.5 + 1e-6 ? 1 : 0;
      } else {
        (h.at_start ? never_start : never_new) += 1;
        new_late += h.at_start ? 0 : 1;
      }
    }
    auto stats = [](std::vector<double> v) {
      nlohmann::json j = {{"n", v.size()}};
      if (v.empty()) return j;
      std::sort(v.begin(), v.end());
      j["median_s"] = v[v.size() / 2];
      j["max_s"] = v.back();
      return j;
    };
    return {{"persons", chains_.size()},
            {"person_frames", frames},
            {"uncovered_person_frames", uncovered},
            {"uncovered_runs_over_1s", runs},
            {"seconds_in_uncovered_runs_over_1s", in_long_runs},
            {"longest_uncovered_run_s", longest},
            {"first_track_latency_new", stats(lat_new)},
            {"first_track_latency_at_start", stats(lat_start)},
            {"new_persons_never_tracked", never_new},
            {"persons_at_start_never_tracked", never_start},
            {"new_persons_first_track_after_0.5s", new_late}};
  }

 private:
  struct Chain {
    double first_t = 0, last_t = -1e18, seen_t = -1e18, first_cov_t = 0, run_start = 0, run_last = 0;
    Eigen::Vector2d last_pos = Eigen::Vector2d::Zero();
    bool at_start = false, covered_ever = false, run_open = false;
    long frames = 0, uncovered = 0, runs_over_1s = 0;
    double longest = 0, in_long_runs = 0;
    bool taken_at(double t) const { return seen_t == t; }
  };
  void close_run(Chain& h) const {
    const double len = h.run_last - h.run_start + (std::isfinite(period_) ? period_ : 0.0);
    h.longest = std::max(h.longest, len);
    if (len > 1.0 + 1e-6) {
      ++h.runs_over_1s;
      h.in_long_runs += len;
    }
    h.run_open = false;
  }
  double match_m_;
  std::map<std::int64_t, std::size_t> chain_of_;
  std::vector<Chain> chains_;
  long frames_ = 0;
  double prev_t_ = 0, period_ = std::numeric_limits<double>::infinity();
};

void usage_bag(FILE* f) {
  std::fprintf(f,
               "usage: attention-eval track-bag --bag FILE --scan-topic T [--odom-topic O] [--gt CSV]\n"
               "                                [--out FILE] [--json] [--leg-model FILE] [--params YAML]\n"
               "                                [--match-distance M] [--leg-threshold P]\n\n"
               "Runs leg detection and the person tracker (single-laser mode) over a ROS 1 bag or an MCAP\n"
               "file (attentiond --record, rosbag2) and writes\n"
               "CSV stamp_s,id,x_m,y_m,state per scan, in the scan's frame (stamp = scan header stamp),\n"
               "to stdout or --out. With --gt (CSV stamp_s,id,x_m,y_m, same frame and stamps) it also\n"
               "prints CLEAR-MOT figures (MOTA, MOTP, identity switches, misses, false positives).\n\n"
               "  --bag FILE           ROS 1 bag (v2.0) or MCAP file (told apart by the MCAP magic)\n"
               "  --scan-topic T       sensor_msgs/LaserScan topic\n"
               "  --odom-topic O       nav_msgs/Odometry topic to compensate robot motion (default: none;\n"
               "                       the laser is taken to sit at the odometry child frame)\n"
               "  --gt CSV             ground truth; scans between its first and last stamp are scored,\n"
               "                       a scan without rows has no people\n"
               "  --out FILE           write the track CSV here instead of stdout\n"
               "  --json               CLEAR-MOT as JSON (needs --gt; the CSV then needs --out)\n"
               "  --leg-model FILE     leg classifier (default %s)\n"
               "  --params YAML        tracker parameters (keys of the `tracking` config section)\n"
               "  --match-distance M   CLEAR-MOT match distance (default 0.75)\n"
               "  --leg-threshold P    leg detector confidence threshold (default: the detector's)\n"
               "  --no-scan-evidence   do not give the tracker the scan (free-space / occupancy evidence)\n"
               "  --gt-legs-topic T    person ground truth from hand-annotated LEGS (geometry_msgs/PoseArray per\n"
               "                       scan, as in leg_tracker's positive_*_extracted bags): legs within\n"
               "                       --gt-pair-distance (0.6 m) are one person at their midpoint, an unpaired\n"
               "                       leg one person at the leg; ids linked scan to scan within 0.5 m; the\n"
               "                       k-th annotation message belongs to the k-th scan. NOT Leigh et al.'s person GT\n"
               "  --gt-pair-distance M pairing distance for --gt-legs-topic (default 0.6)\n"
               "  --gt-out FILE        write the derived person ground truth (stamp_s,id,x_m,y_m)\n"
               "  --detections-out FILE  write every leg detection (stamp_s,x_m,y_m,confidence,two_legs)\n"
               "  --gt-foreground      person ground truth for a STATIONARY scanner without annotations:\n"
               "                       returns > 0.3 m nearer than the beam's background (90th percentile of\n"
               "                       its ranges over the recording), grouped within 0.6 m; not hand-made\n",
               default_model().c_str());
}

}  // namespace

int track_bag(int argc, char** argv) {
  std::string bag_path, scan_topic, odom_topic, gt_path, out_path, model = default_model(), params_file;
  bool json = false, scan_evidence = true, gt_foreground = false;
  double match = 0.75, leg_threshold = -1, gt_pair = 0.6;
  std::string gt_legs_topic, gt_out_path, det_out_path;
  for (tools::ArgCursor args(argc, argv); args.next();) {
    const std::string& a = args.option();
    if (a == "--help" || a == "-h") {
      usage_bag(stdout);
      return 0;
    } else if (a == "--bag") bag_path = args.value();
    else if (a == "--scan-topic") scan_topic = args.value();
    else if (a == "--odom-topic") odom_topic = args.value();
    else if (a == "--gt") gt_path = args.value();
    else if (a == "--out") out_path = args.value();
    else if (a == "--json") json = true;
    else if (a == "--leg-model") model = args.value();
    else if (a == "--params") params_file = args.value();
    else if (a == "--match-distance") match = args.real();
    else if (a == "--leg-threshold") leg_threshold = args.real();
    else if (a == "--no-scan-evidence") scan_evidence = false;
    else if (a == "--gt-legs-topic") gt_legs_topic = args.value();
    else if (a == "--gt-pair-distance") gt_pair = args.real();
    else if (a == "--gt-out") gt_out_path = args.value();
    else if (a == "--detections-out") det_out_path = args.value();
    else if (a == "--gt-foreground") gt_foreground = true;
    else {
      usage_bag(stderr);
      throw std::runtime_error("unknown option " + a);
    }
  }
  if (bag_path.empty() || scan_topic.empty()) {
    usage_bag(stderr);
    throw std::runtime_error("--bag and --scan-topic are required");
  }
  if (!gt_path.empty() && !gt_legs_topic.empty()) throw std::runtime_error("--gt and --gt-legs-topic exclude each other");
  if (gt_foreground && (!gt_path.empty() || !gt_legs_topic.empty()))
    throw std::runtime_error("--gt-foreground excludes --gt and --gt-legs-topic");
  const bool have_gt = !gt_path.empty() || !gt_legs_topic.empty() || gt_foreground;
  if (json && !have_gt) throw std::runtime_error("--json needs --gt or --gt-legs-topic (it prints CLEAR-MOT)");
  if (json && out_path.empty()) throw std::runtime_error("--json needs --out for the track CSV");

  ScanInput input(bag_path, scan_topic, odom_topic);
  // annotated legs, one message per scan in file order (as load_annotated_scans pairs them:
  // the extracted bags' annotation headers do not carry the scan's stamp)
  std::vector<std::vector<Eigen::Vector2d>> gt_legs;
  if (!gt_legs_topic.empty()) {
    if (input.is_mcap()) throw std::runtime_error("--gt-legs-topic needs a ROS 1 bag (" + bag_path + " is MCAP)");
    gt_legs = replay::load_annotations(bag_path, gt_legs_topic);
    if (gt_legs.size() != input.scan_count())
      throw std::runtime_error(bag_path + ": " + std::to_string(input.scan_count()) + " scans but " +
                               std::to_string(gt_legs.size()) + " annotation messages on " + gt_legs_topic);
  }
  LegGtBuilder leg_gt(gt_pair, 0.5);
  std::optional<ForegroundGt> fg_gt;
  if (gt_foreground) {
    std::vector<hal::LaserScan> all;
    if (input.is_mcap()) ScanInput(bag_path, scan_topic, "").run([&](const hal::LaserScan& s, double) { all.push_back(s); }, {});
    else all = replay::load_scans(bag_path, {scan_topic});
    fg_gt.emplace(std::move(all), 0.3);
  }
  std::unique_ptr<FILE, int (*)(FILE*)> gt_out(nullptr, &std::fclose);
  if (!gt_out_path.empty()) {
    if (gt_legs_topic.empty() && !gt_foreground) throw std::runtime_error("--gt-out needs --gt-legs-topic or --gt-foreground");
    gt_out.reset(std::fopen(gt_out_path.c_str(), "w"));
    if (!gt_out) throw std::runtime_error("cannot write '" + gt_out_path + "'");
    std::fprintf(gt_out.get(), "stamp_s,id,x_m,y_m\n");
  }

  std::unique_ptr<FILE, int (*)(FILE*)> det_out(nullptr, &std::fclose);
  if (!det_out_path.empty()) {
    det_out.reset(std::fopen(det_out_path.c_str(), "w"));
    if (!det_out) throw std::runtime_error("cannot write '" + det_out_path + "'");
    std::fprintf(det_out.get(), "stamp_s,x_m,y_m,confidence,two_legs\n");
  }
  core::people::LegDetectorParams lp;
  if (leg_threshold >= 0) lp.confidence_threshold = leg_threshold;
  const core::people::LegDetector legs(lp, model);
  core::tracking::PersonTracker tracker(load_tracker_params(params_file, true));
  std::optional<std::map<std::int64_t, std::vector<MotObject>>> gt;
  if (!gt_path.empty()) gt = load_gt(gt_path);
  ClearMot mot(match);
  TrackLife life(match);

  FILE* out = stdout;
  std::unique_ptr<FILE, int (*)(FILE*)> out_file(nullptr, &std::fclose);
  if (!out_path.empty()) {
    out_file.reset(std::fopen(out_path.c_str(), "w"));
    if (!out_file) throw std::runtime_error("cannot write '" + out_path + "'");
    out = out_file.get();
  }
  std::fprintf(out, "stamp_s,id,x_m,y_m,state\n");

  tools::Progress progress("track-bag", input.message_count());
  Eigen::Isometry3d odom_T_base = Eigen::Isometry3d::Identity();
  core::people::Tracks tracks;
  std::vector<MotObject> hyp;
  std::size_t scans = 0, track_rows = 0, k = 0, leg_count = 0;
  std::set<std::uint32_t> ids;
  if (input.has_counts())
    std::fprintf(stderr, "track-bag: %s (%s), %zu scans on %s\n", bag_path.c_str(), input.format(), input.scan_count(),
                 scan_topic.c_str());
  else
    std::fprintf(stderr, "track-bag: %s (%s without a summary: cut short?), reading %s to the end\n", bag_path.c_str(),
                 input.format(), scan_topic.c_str());
  const auto on_odom = [&](const hal::Odometry& o) {
    progress.update(++k);
    odom_T_base = hal::odom_to_base(o);
  };
  const auto on_scan = [&](const hal::LaserScan& scan, double stamp_s) {
    progress.update(++k);
    ++scans;
    // The scan frame is the tracking "base" frame: the output is in the scan's frame.
    const core::people::Detections d = legs.detect(scan);
    leg_count += d.size();
    if (det_out)
      for (const auto& x : d)
        std::fprintf(det_out.get(), "%.6f,%.4f,%.4f,%.3f,%d\n", stamp_s, x.position_m.x(),
                     x.position_m.y(), x.confidence, x.two_leg_segment ? 1 : 0);
    if (scan_evidence) tracker.set_leg_scan(&scan, Eigen::Isometry3d::Identity());
    tracker.update(scan.header.stamp, odom_T_base, d, {});
    tracker.tracks(tracks);
    hyp.clear();
    for (const auto& t : tracks) {
      std::fprintf(out, "%.6f,%u,%.4f,%.4f,%s\n", stamp_s, t.id, t.position_base_m.x(), t.position_base_m.y(),
                   core::people::to_string(t.state));
      hyp.push_back({t.id, t.position_base_m});
      ids.insert(t.id);
      ++track_rows;
    }
    if (!gt_legs.empty()) {
      const auto persons = leg_gt.persons(stamp_s, gt_legs[scans - 1]);
      for (const auto& g : persons)
        if (gt_out) std::fprintf(gt_out.get(), "%.6f,%lld,%.4f,%.4f\n", stamp_s, static_cast<long long>(g.id), g.position_m.x(), g.position_m.y());
      mot.add_frame(persons, hyp);
      life.add_frame(stamp_s, persons, hyp);
    }
    if (fg_gt) {
      const auto persons = fg_gt->persons(scan);
      if (gt_out)
        for (const auto& g : persons)
          std::fprintf(gt_out.get(), "%.6f,%lld,%.4f,%.4f\n", stamp_s, static_cast<long long>(g.id), g.position_m.x(),
                       g.position_m.y());
      mot.add_frame(persons, hyp);
      life.add_frame(stamp_s, persons, hyp);
    }
    if (gt && !gt->empty()) {
      const std::int64_t us = std::llround(stamp_s * 1e6);
      if (us >= gt->begin()->first - 500 && us <= gt->rbegin()->first + 500) {
        auto it = gt->lower_bound(us - 500);  // same stamp within 0.5 ms
        static const std::vector<MotObject> kNone;
        const bool hit = it != gt->end() && std::llabs(it->first - us) <= 500;
        mot.add_frame(hit ? it->second : kNone, hyp);
        life.add_frame(stamp_s, hit ? it->second : kNone, hyp);
      }
    }
  };
  input.run(on_scan, on_odom);
  progress.done();
  std::fprintf(stderr, "track-bag: %zu scans, %zu leg detections (%.2f per scan), %zu track rows, %zu distinct tracks\n",
               scans, leg_count, scans ? static_cast<double>(leg_count) / scans : 0.0, track_rows, ids.size());
  if (have_gt) {
    const auto r = mot.result();
    nlohmann::json j = mot_json(r);
    j["track_life"] = life.json();
    j["leg_detections_per_scan"] = scans ? static_cast<double>(leg_count) / static_cast<double>(scans) : 0.0;
    if (json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      print_mot_text(out_path.empty() ? stderr : stdout, "track-bag", r, match);
      std::fprintf(out_path.empty() ? stderr : stdout, "  track life       %s\n", j["track_life"].dump().c_str());
    }
  }
  return 0;
}

// -------------------------------------------------------------------- tracking ----

namespace {

void usage_sim(FILE* f) {
  std::fprintf(f,
               "usage: attention-eval tracking --scenario S [--json] [--duration S] [--leg-model FILE]\n"
               "                               [--params YAML] [--single-laser] [--verify-rate HZ]\n\n"
               "Runs a simulated scenario in lockstep with the whole person-awareness loop (lasers ->\n"
               "leg/torso detectors -> tracker; colour camera -> verifier; gaze -> simulated head) and\n"
               "prints CLEAR-MOT (0.75 m) against ground truth, the time from entering the laser's view\n"
               "to verification per person, and the number of non-person tracks ever verified.\n\n"
               "  --scenario S      scenario YAML file, or a name in config/scenarios/ (e.g. demo)\n"
               "  --json            JSON on stdout\n"
               "  --duration S      simulated seconds (default: the scenario's)\n"
               "  --leg-model FILE  leg classifier (default %s)\n"
               "  --params YAML     tracker parameters (keys of the `tracking` config section)\n"
               "  --single-laser    ignore the torso laser (legs only)\n"
               "  --verify-rate HZ  colour frames given to the verifier per second (default 5)\n"
               "  --frames-csv FILE per tracker update: ground truth, leg detections and tracks (base frame)\n"
               "                    as CSV t_s,kind,id,x_m,y_m,extra (kind gt|leg|torso|track; extra = leg\n"
               "                    confidence, or the track's detection rate, negative if verified)\n"
               "  --no-scan-evidence do not give the tracker the low scan (free-space / occupancy evidence)\n",
               default_model().c_str());
}

std::string find_scenario(const std::string& s) {
  for (const std::string& p : {s, "config/scenarios/" + s + ".yaml", std::string(ATT_TRACKING_SCENARIOS) + "/" + s + ".yaml"}) {
    std::ifstream f(p);
    if (f) return p;
  }
  throw std::runtime_error("scenario '" + s + "' not found (a file, or a name in config/scenarios/)");
}

struct PersonStats {
  std::string name;
  std::optional<double> entered_s, verified_s;
};

class Loop : public sim::LockstepVisitor {
 public:
  Loop(const sim::World& world, sim::Lockstep& ls, const std::string& model, core::tracking::TrackerParams tp,
       bool single_laser, double verify_rate_hz)
      : world_(world),
        ls_(ls),
        geo_(world.geometry()),
        legs_(core::people::LegDetectorParams{}, model),
        tracker_(tp),
        gaze_({}, world.geometry()),
        single_laser_(single_laser),
        verify_rate_hz_(verify_rate_hz) {}

  void on_odometry(const hal::Odometry& o) override { odom_T_base_ = hal::odom_to_base(o); }
  void on_joints(const hal::JointStates& j) override { joints_.push(j); }

  void on_laser(int which, const hal::LaserScan& scan) override {
    if (which == 0) {
      core::tracking::to_base(legs_.detect(scan), geo_.laser_low.transform(), legs_base_);
      low_scan_ = scan;
      have_low_scan_ = true;
      leg_detections_ += legs_base_.size();
      have_legs_ = true;
      if (single_laser_) step(scan.header.stamp);
      return;
    }
    if (single_laser_) return;
    core::tracking::to_base(torso_.detect(scan), geo_.laser_high.transform(), torsos_base_);
    torso_detections_ += torsos_base_.size();
    step(scan.header.stamp);
  }

  void on_colour(const hal::ColourImage& img) override {
    // the verifier runs at verify_rate_hz (the daemon's verification thread drops frames too)
    if (have_verified_ && hal::to_seconds(img.header.stamp - last_verify_) < 1.0 / verify_rate_hz_ - 1e-6) return;
    have_verified_ = true;
    last_verify_ = img.header.stamp;
    const auto q = joints_.at(img.header.stamp);
    if (!q) return;
    const Eigen::Isometry3d base_T_opt = geo_.base_to_colour_optical(*q);
    verifications_.clear();
    verifier_.process(img, base_T_opt, tracks_, verifications_);
    const double s = hal::to_seconds(img.header.stamp - world_.t0());
    const auto truth = world_.ground_truth(img.header.stamp);
    for (const auto& v : verifications_) {
      tracker_.on_verified(v.track_id, img.header.stamp, v.face_height_m);
      ++verification_events_;
      // which person (if any) is this track on?
      const core::people::Track* tr = nullptr;
      for (const auto& t : tracks_)
        if (t.id == v.track_id) tr = &t;
      if (!tr) continue;
      int best = -1;
      double best_d = 0.75;
      for (std::size_t i = 0; i < truth.persons.size(); ++i) {
        const auto& p = truth.persons[i];
        if (!p.present) continue;
        const Eigen::Vector3d pb = truth.world_to_base.inverse() * p.position_m;
        const double d = (pb.head<2>() - tr->position_base_m).norm();
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(i);
        }
      }
      if (best < 0) {
        false_verified_.insert(v.track_id);
      } else {
        auto& ps = person(truth.persons[static_cast<std::size_t>(best)]);
        if (!ps.verified_s) ps.verified_s = s;
      }
    }
    ++colour_frames_;
  }

  bool keep_running(hal::Time) override { return true; }
  void set_frames_csv(FILE* f) { frames_ = f; }

  ClearMotResult mot() const { return mot_.result(); }
  ClearMotResult mot_verified() const { return mot_verified_.result(); }
  const std::map<int, PersonStats>& persons() const { return persons_; }
  std::size_t false_verifications() const { return false_verified_.size(); }
  std::size_t verification_events() const { return verification_events_; }
  std::size_t tracker_updates() const { return updates_; }
  std::size_t colour_frames() const { return colour_frames_; }
  std::size_t max_tracks() const { return max_tracks_; }
  std::size_t leg_detections() const { return leg_detections_; }
  std::size_t torso_detections() const { return torso_detections_; }

 private:
  PersonStats& person(const sim::PersonTruth& p) {
    auto& ps = persons_[p.id];
    ps.name = p.name;
    return ps;
  }

  void step(hal::Time t) {
    if (!have_legs_) return;
    if (scan_evidence_ && have_low_scan_) tracker_.set_leg_scan(&low_scan_, geo_.laser_low.transform());
    tracker_.update(t, odom_T_base_, legs_base_, single_laser_ ? kEmpty : torsos_base_);
    tracker_.tracks(tracks_);
    ++updates_;
    max_tracks_ = std::max(max_tracks_, tracks_.size());
    // gaze
    const auto q = joints_.latest();
    std::array<double, hal::kJointCount> qn{};
    if (q) qn = q->position_rad;
    const auto d = gaze_.update(t, tracks_, qn, odom_T_base_);
    if (d.viewed) tracker_.on_viewed(*d.viewed);
    ls_.head().command(d.command);
    // CLEAR-MOT against the people inside the low laser's field of view
    const auto truth = world_.ground_truth(t);
    const double s = hal::to_seconds(t - world_.t0());
    gt_.clear();
    const Eigen::Isometry3d base_T_world = truth.world_to_base.inverse();
    const Eigen::Isometry3d laser_T_base = geo_.laser_low.transform().inverse();
    const auto& lp = world_.sensors().laser_low;
    for (const auto& p : truth.persons) {
      if (!p.present) continue;
      const Eigen::Vector3d pb = base_T_world * p.position_m;
      const Eigen::Vector3d pl = laser_T_base * Eigen::Vector3d(pb.x(), pb.y(), geo_.laser_low.xyz_m.z());
      const double bearing = std::atan2(pl.y(), pl.x()) * 180.0 / M_PI;
      if (std::abs(bearing) > 0.5 * lp.fov_deg || pl.head<2>().norm() > kMaxGtRangeM) continue;
      gt_.push_back({p.id, pb.head<2>()});
      auto& ps = person(p);
      if (!ps.entered_s) ps.entered_s = s;
    }
    hyp_.clear();
    hyp_verified_.clear();
    for (const auto& tr : tracks_) {
      hyp_.push_back({tr.id, tr.position_base_m});
      if (tr.state == core::people::TrackState::kVerified) hyp_verified_.push_back({tr.id, tr.position_base_m});
    }
    mot_.add_frame(gt_, hyp_);
    mot_verified_.add_frame(gt_, hyp_verified_);
    if (frames_) {
      for (const auto& g : gt_) std::fprintf(frames_, "%.4f,gt,%lld,%.3f,%.3f,0\n", s, static_cast<long long>(g.id), g.position_m.x(), g.position_m.y());
      for (const auto& l : legs_base_) std::fprintf(frames_, "%.4f,leg,0,%.3f,%.3f,%.3f\n", s, l.position_m.x(), l.position_m.y(), l.confidence);
      if (!single_laser_)
        for (const auto& l : torsos_base_) std::fprintf(frames_, "%.4f,torso,0,%.3f,%.3f,%.3f\n", s, l.position_m.x(), l.position_m.y(), l.confidence);
      for (const auto& tr : tracks_)
        std::fprintf(frames_, "%.4f,track,%u,%.3f,%.3f,%.3f\n", s, tr.id, tr.position_base_m.x(), tr.position_base_m.y(),
                     tr.state == core::people::TrackState::kVerified ? -tr.detection_rate - 1e-3 : tr.detection_rate);
    }
  }

  static constexpr double kMaxGtRangeM = 8.0;
  inline static const core::people::Detections kEmpty{};
  const sim::World& world_;
  sim::Lockstep& ls_;
  hal::RobotGeometry geo_;
  core::people::LegDetector legs_;
  core::people::TorsoDetector torso_;
  core::tracking::PersonTracker tracker_;
  core::verify::Verifier verifier_;
  core::gaze::GazeScheduler gaze_;
  bool single_laser_;
  double verify_rate_hz_;
  bool have_verified_ = false;
  hal::Time last_verify_{};
  hal::JointHistory joints_;
  Eigen::Isometry3d odom_T_base_ = Eigen::Isometry3d::Identity();
  core::people::Detections legs_base_, torsos_base_;
  bool have_legs_ = false;
  core::people::Tracks tracks_;
  std::vector<core::verify::Verification> verifications_;
  ClearMot mot_, mot_verified_;
  std::vector<MotObject> gt_, hyp_, hyp_verified_;
  std::map<int, PersonStats> persons_;
  std::set<std::uint32_t> false_verified_;
  std::size_t verification_events_ = 0, updates_ = 0, colour_frames_ = 0, max_tracks_ = 0;
  std::size_t leg_detections_ = 0, torso_detections_ = 0;
  FILE* frames_ = nullptr;
  hal::LaserScan low_scan_;
  bool have_low_scan_ = false;
  bool scan_evidence_ = true;

 public:
  void set_scan_evidence(bool on) { scan_evidence_ = on; }
};

}  // namespace

int tracking(int argc, char** argv) {
  std::string scenario, model = default_model(), params_file, frames_path;
  bool json = false, single_laser = false, scan_evidence = true;
  double duration = -1, verify_rate = 5.0;
  for (tools::ArgCursor args(argc, argv); args.next();) {
    const std::string& a = args.option();
    if (a == "--help" || a == "-h") {
      usage_sim(stdout);
      return 0;
    } else if (a == "--scenario") scenario = args.value();
    else if (a == "--json") json = true;
    else if (a == "--duration") duration = args.real();
    else if (a == "--leg-model") model = args.value();
    else if (a == "--params") params_file = args.value();
    else if (a == "--single-laser") single_laser = true;
    else if (a == "--verify-rate") verify_rate = args.real();
    else if (a == "--frames-csv") frames_path = args.value();
    else if (a == "--no-scan-evidence") scan_evidence = false;
    else {
      usage_sim(stderr);
      throw std::runtime_error("unknown option " + a);
    }
  }
  if (scenario.empty()) {
    usage_sim(stderr);
    throw std::runtime_error("--scenario is required");
  }
  const std::string path = find_scenario(scenario);
  sim::World world(sim::load_scenario(path), hal::RobotGeometry{}, sim::SensorProfiles{});
  sim::LockstepOptions lo;
  lo.duration_s = duration;
  lo.tof = false;  // not used by person awareness
  sim::Lockstep ls(world, lo);
  if (!(verify_rate > 0)) throw std::runtime_error("--verify-rate must be > 0");
  Loop loop(world, ls, model, load_tracker_params(params_file, single_laser), single_laser, verify_rate);
  std::unique_ptr<FILE, int (*)(FILE*)> frames(nullptr, &std::fclose);
  if (!frames_path.empty()) {
    frames.reset(std::fopen(frames_path.c_str(), "w"));
    if (!frames) throw std::runtime_error("cannot write '" + frames_path + "'");
    std::fprintf(frames.get(), "t_s,kind,id,x_m,y_m,extra\n");
    loop.set_frames_csv(frames.get());
  }
  loop.set_scan_evidence(scan_evidence);
  ls.run(loop);

  const auto r = loop.mot();
  const auto rv = loop.mot_verified();
  nlohmann::json persons = nlohmann::json::array();
  for (const auto& [id, p] : loop.persons()) {
    nlohmann::json j{{"id", id}, {"name", p.name}};
    j["entered_view_s"] = p.entered_s ? nlohmann::json(*p.entered_s) : nlohmann::json(nullptr);
    j["verified_s"] = p.verified_s ? nlohmann::json(*p.verified_s) : nlohmann::json(nullptr);
    j["time_to_verification_s"] =
        (p.entered_s && p.verified_s) ? nlohmann::json(*p.verified_s - *p.entered_s) : nlohmann::json(nullptr);
    persons.push_back(j);
  }
  if (json) {
    nlohmann::json j = mot_json(r);
    j["scenario"] = world.scenario().name;
    j["false_verifications"] = loop.false_verifications();
    j["verification_times"] = persons;
    j["verified_only"] = mot_json(rv);
    j["tracker_updates"] = loop.tracker_updates();
    j["colour_frames"] = loop.colour_frames();
    j["verification_events"] = loop.verification_events();
    j["max_tracks"] = loop.max_tracks();
    j["leg_detections"] = loop.leg_detections();
    j["torso_detections"] = loop.torso_detections();
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("scenario %s: %zu tracker updates, %zu leg / %zu torso detections, %zu colour frames verified, "
                "%zu verification events, max %zu tracks\n",
                world.scenario().name.c_str(), loop.tracker_updates(), loop.leg_detections(), loop.torso_detections(),
                loop.colour_frames(), loop.verification_events(), loop.max_tracks());
    print_mot_text(stdout, "all tracks", r, 0.75);
    print_mot_text(stdout, "verified tracks only", rv, 0.75);
    std::printf("non-person tracks ever verified: %zu\n", loop.false_verifications());
    for (const auto& p : persons) std::printf("person %s\n", p.dump().c_str());
  }
  return 0;
}

}  // namespace att::eval
