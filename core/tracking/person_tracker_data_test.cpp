// Track life on real scans (issue 16): the shipped leg model and the tracker in
// single-laser mode over leg_tracker's annotated recordings (tests/data/laser, 7.5 Hz,
// 768 beams). A person is "covered" in a scan if a track lies within 0.75 m of them
// (annotated legs within 0.6 m paired into one person at their midpoint, as track-bag's
// derived ground truth). The extracted bags are cut into walks (gaps of ~10 s); each
// walk starts with its walker already in view.
//   - positives 1-4 and 6 (the development bags): every walker of every walk is covered
//     within 0.8 s of the walk's first scan, and, once covered, never uncovered for more
//     than 1 s (the bags hold walkers and a slow one who stands about, positive_4);
//   - positive_7 (held out, never trained or tuned on): every walk's walker covered
//     within 3.5 s (it was 4.7 s before issue 16), uncovered runs > 1 s sum to <= 8 s
//     of the bag's 35 s (was 12 s).
//   - negative_2 (no people; the robot moves, the bag has no odometry, so clutter drifts
//     through the scan frame like a walker): at most 85 track rows (scans x tracks) over
//     its 1304 scans of three scanners; 77 at the commit, 97 with lone-leg seeds
//     promoted at confidence 0.3 (seed_single_min_confidence 0), 50 before issue 16.
// Floors = the figures measured at the commit (docs/eval/tracking.md) plus a margin.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <tuple>
#include <utility>

#include "core/people/leg_autolabel.hpp"
#include "core/people/leg_detector.hpp"
#include "core/tracking/person_tracker.hpp"
#include "drivers/replay/annotated_scans.hpp"

namespace att::core::tracking {
namespace {

const std::string kData = std::string(ATT_DATA_DIR) + "/laser/";
const std::string kModel = std::string(ATT_SOURCE_ROOT) + "/config/models/legs.yaml";

std::vector<Eigen::Vector2d> persons_of(const std::vector<Eigen::Vector2d>& legs) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < legs.size(); ++a)
    for (std::size_t b = a + 1; b < legs.size(); ++b)
      if ((legs[a] - legs[b]).norm() <= 0.6) pairs.emplace_back((legs[a] - legs[b]).norm(), a, b);
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> used(legs.size(), 0);
  std::vector<Eigen::Vector2d> out;
  for (const auto& [d, a, b] : pairs) {
    if (used[a] || used[b]) continue;
    used[a] = used[b] = 1;
    out.push_back(0.5 * (legs[a] + legs[b]));
  }
  for (std::size_t a = 0; a < legs.size(); ++a)
    if (!used[a]) out.push_back(legs[a]);
  return out;
}

struct Walk {
  double first_cover_s = -1;     ///< from the walk's first scan; -1 = never covered
  double longest_gap_s = 0;      ///< longest uncovered run after the first coverage
  double long_gaps_s = 0;        ///< total of uncovered runs > 1 s (from the walk's start)
};

// One walk per run of scans without a gap of more than 1 s. "Covered" = every annotated
// person of the scan has a track within 0.75 m.
std::vector<Walk> walks_of(const std::string& bag) {
  const people::LegDetector det({}, kModel);
  const auto frames = drivers::replay::load_annotated_scans(kData + bag);
  TrackerParams tp;
  tp.single_laser = true;
  PersonTracker tr(tp);
  std::vector<Walk> walks;
  double start = 0, prev = -1e9, gap_start = -1, last_uncovered = 0;
  for (const auto& f : frames) {
    const double t = hal::to_seconds(f.scan.header.stamp.time_since_epoch());
    if (t - prev > 1.0) {
      if (!walks.empty() && gap_start >= 0 && last_uncovered - gap_start + 0.133 > 1.0)
        walks.back().long_gaps_s += last_uncovered - gap_start + 0.133;
      walks.emplace_back();
      start = t;
      gap_start = -1;
    }
    prev = t;
    const auto d = det.detect(f.scan);
    tr.set_leg_scan(&f.scan, Eigen::Isometry3d::Identity());
    tr.update(f.scan.header.stamp, Eigen::Isometry3d::Identity(), d, {});
    const auto tracks = tr.tracks();
    bool covered = true;
    for (const auto& p : persons_of(f.annotations_m)) {
      bool c = false;
      for (const auto& x : tracks) c = c || (x.position_base_m - p).norm() <= 0.75;
      covered = covered && c;
    }
    Walk& w = walks.back();
    if (covered) {
      if (w.first_cover_s < 0) w.first_cover_s = t - start;
      if (gap_start >= 0) {
        const double len = t - gap_start;
        if (w.first_cover_s < t - start) w.longest_gap_s = std::max(w.longest_gap_s, len);
        if (len > 1.0) w.long_gaps_s += len;
        gap_start = -1;
      }
    } else {
      if (gap_start < 0) gap_start = t;
      last_uncovered = t;
    }
  }
  if (!walks.empty() && gap_start >= 0 && last_uncovered - gap_start + 0.133 > 1.0)
    walks.back().long_gaps_s += last_uncovered - gap_start + 0.133;
  return walks;
}

TEST(PersonTrackerData, DevelopmentWalkersGetATrackQuicklyAndKeepIt) {
  for (const char* bag : {"positive_1_extracted.bag", "positive_2_extracted.bag", "positive_3_extracted.bag",
                          "positive_4_extracted.bag", "positive_6_extracted.bag"}) {
    const auto walks = walks_of(bag);
    ASSERT_FALSE(walks.empty()) << bag;
    for (std::size_t k = 0; k < walks.size(); ++k) {
      EXPECT_GE(walks[k].first_cover_s, 0.0) << bag << " walk " << k;
      EXPECT_LE(walks[k].first_cover_s, 0.8) << bag << " walk " << k;
      EXPECT_LE(walks[k].longest_gap_s, 1.0) << bag << " walk " << k;
    }
  }
}

TEST(PersonTrackerData, HeldOutPositive7WalkersAreTracked) {
  const auto walks = walks_of("positive_7_extracted.bag");
  ASSERT_EQ(walks.size(), 4u);
  double long_gaps = 0;
  for (std::size_t k = 0; k < walks.size(); ++k) {
    EXPECT_GE(walks[k].first_cover_s, 0.0) << "walk " << k;
    EXPECT_LE(walks[k].first_cover_s, 3.5) << "walk " << k;
    long_gaps += walks[k].long_gaps_s;
  }
  EXPECT_LE(long_gaps, 8.0);
}

// Track rows (tracks reported, summed over scans) of the tracker on one topic of a bag.
std::size_t track_rows(const std::string& bag, const std::string& topic, const TrackerParams& tp) {
  const people::LegDetector det({}, kModel);
  PersonTracker tr(tp);
  std::size_t rows = 0;
  for (const auto& s : drivers::replay::load_scans(kData + bag, {topic})) {
    const auto d = det.detect(s);
    tr.set_leg_scan(&s, Eigen::Isometry3d::Identity());
    tr.update(s.header.stamp, Eigen::Isometry3d::Identity(), d, {});
    rows += tr.size();
  }
  return rows;
}

TEST(PersonTrackerData, FewFalseTracksWithoutPeople) {
  TrackerParams tp;
  tp.single_laser = true;
  std::size_t rows = 0;
  for (const char* topic : {"/left_scan", "/rear_scan", "/right_scan"}) rows += track_rows("negative_2.bag", topic, tp);
  EXPECT_LE(rows, 85u) << "track rows " << rows;
  RecordProperty("track_rows", static_cast<int>(rows));
  // the fixed failure: lone-leg seeds at 0.36-0.46 on /rear_scan and /right_scan
  tp.seed_single_min_confidence = 0.0;
  std::size_t rows_off = 0;
  for (const char* topic : {"/left_scan", "/rear_scan", "/right_scan"})
    rows_off += track_rows("negative_2.bag", topic, tp);
  EXPECT_GT(rows_off, rows);
  RecordProperty("track_rows_lone_leg_rule_off", static_cast<int>(rows_off));
}


// positive_not_extracted_positive_5 (the session of positives 1-4, never annotated, not
// trained on by the shipped model): people walking and standing 0.3-2 m from the scanner.
// Ground truth = the person labels of core/people/leg_autolabel (foreground segments
// tracked, kept while the track moves), one person per labelled blob. At HEAD 569 of 591
// person-scans are covered, the five people get a track after 0 / 0 / 0 / 0 / 2.3 s, and
// one uncovered run lasts longer than 1 s (2.0 s).
TEST(PersonTrackerData, NearAndStandingPeopleOfAnUntrainedRecordingAreTracked) {
  const auto scans = drivers::replay::load_scans(kData + "positive_not_extracted_positive_5.bag");
  ASSERT_EQ(scans.size(), 296u);
  const auto labels = people::auto_label_people(scans, people::LegDetectorParams{}, people::AutoLabelParams{});
  std::vector<std::map<int, std::pair<Eigen::Vector2d, int>>> gt(scans.size());  // scan -> person -> (sum, n)
  for (const auto& l : labels)
    if (l.label > 0) {
      auto& e = gt[l.scan].try_emplace(l.track, Eigen::Vector2d::Zero(), 0).first->second;
      e.first += l.position_m;
      ++e.second;
    }
  const people::LegDetector det({}, kModel);
  TrackerParams tp;
  tp.single_laser = true;
  PersonTracker tr(tp);
  std::map<int, double> first_seen, first_cover, gap_start;
  int frames = 0, covered = 0;
  double long_gaps = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const auto& s = scans[k];
    const double t = hal::to_seconds(s.header.stamp.time_since_epoch());
    tr.set_leg_scan(&s, Eigen::Isometry3d::Identity());
    tr.update(s.header.stamp, Eigen::Isometry3d::Identity(), det.detect(s), {});
    const auto tracks = tr.tracks();
    for (const auto& [id, e] : gt[k]) {
      const Eigen::Vector2d p = e.first / e.second;
      bool c = false;
      for (const auto& x : tracks) c = c || (x.position_base_m - p).norm() <= 0.75;
      ++frames;
      covered += c ? 1 : 0;
      first_seen.try_emplace(id, t);
      if (c) {
        first_cover.try_emplace(id, t);
        if (gap_start.count(id) && t - gap_start[id] > 1.0) long_gaps += t - gap_start[id];
        gap_start.erase(id);
      } else if (first_cover.count(id)) {
        gap_start.try_emplace(id, t);
      }
    }
  }
  ASSERT_GE(first_seen.size(), 4u);
  for (const auto& [id, t0] : first_seen) {
    ASSERT_TRUE(first_cover.count(id)) << "person " << id << " never tracked";
    EXPECT_LE(first_cover[id] - t0, 3.0) << "person " << id;
  }
  EXPECT_GE(covered, frames * 9 / 10) << covered << " of " << frames;
  EXPECT_LE(long_gaps, 3.0);
  RecordProperty("covered", covered);
  RecordProperty("person_frames", frames);
}

}  // namespace
}  // namespace att::core::tracking
