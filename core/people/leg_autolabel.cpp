#include "core/people/leg_autolabel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>

namespace att::core::people {

namespace {

struct Cand {
  Eigen::Vector2d c;
  double width = 0;
  int points = 0;
  double fg = 0;  // foreground fraction
};

struct Blob {
  std::vector<std::size_t> cands;  // indices into the scan's candidates
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double extent = 0;
  int track = -1;
};

struct Obs {
  std::size_t scan, blob;
  double t;
  Eigen::Vector2d c;
};

struct Track {
  std::vector<Obs> obs;
  Eigen::Vector2d last = Eigen::Vector2d::Zero();
  int missed = 0;
  int scans = 0;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  bool open = true;
};

}  // namespace

std::vector<AutoLabel> auto_label_people(const std::vector<hal::LaserScan>& scans, const LegDetectorParams& p,
                                         const AutoLabelParams& a) {
  std::vector<AutoLabel> out;
  if (scans.empty()) return out;
  for (const auto& s : scans)
    if (s.ranges_m.size() != scans.front().ranges_m.size())
      throw std::invalid_argument("auto_label_people: scans with different beam counts (not one scanner)");

  // 1. points of every scan, background per (reference) beam; a missing return counts as +inf
  std::vector<ScanPoints> pts(scans.size());
  std::size_t beams = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    scan_to_reference_points(scans[k], pts[k], p.max_range_m);
    if (!pts[k].beam.empty()) beams = std::max<std::size_t>(beams, pts[k].beam.back() + 1);
  }
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<std::vector<float>> per_beam(beams, std::vector<float>(scans.size(), inf));
  for (std::size_t k = 0; k < scans.size(); ++k)
    for (std::size_t i = 0; i < pts[k].size(); ++i) per_beam[pts[k].beam[i]][k] = pts[k].range_m[i];
  std::vector<float> background(beams, inf);
  const auto q = static_cast<std::size_t>(
      std::clamp(a.background_percentile, 0.0, 1.0) * static_cast<double>(scans.size() - 1) + 0.5);
  for (std::size_t b = 0; b < beams; ++b) {
    auto& v = per_beam[b];
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(q), v.end());
    background[b] = v[q];
  }
  per_beam.clear();

  // 2.-3. candidates, blobs, tracks
  std::vector<Track> tracks;
  std::vector<std::vector<Cand>> cands(scans.size());
  std::vector<std::vector<Blob>> blobs(scans.size());
  std::vector<Segment> segs;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const ScanPoints& P = pts[k];
    segment_points(P, p.segment_jump_m, segs);
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const Segment s = segs[i];
      if (static_cast<int>(s.size()) < p.min_points) continue;
      if ((P.xy[s.end - 1] - P.xy[s.begin]).norm() > p.max_width_m) continue;
      const SegmentDescription d = describe_segment(P, segs, i);
      int fg = 0;
      for (std::uint32_t j = s.begin; j < s.end; ++j)
        fg += P.range_m[j] < background[P.beam[j]] - static_cast<float>(a.foreground_margin_m) ? 1 : 0;
      cands[k].push_back({d.centroid_m, d.width_m, static_cast<int>(s.size()),
                          static_cast<double>(fg) / static_cast<double>(s.size())});
    }
    // single-linkage groups of foreground candidates
    const auto& C = cands[k];
    std::vector<int> group(C.size(), -1);
    int groups = 0;
    for (std::size_t i = 0; i < C.size(); ++i) {
      if (C[i].fg < a.foreground_fraction || group[i] >= 0) continue;
      group[i] = groups;
      std::vector<std::size_t> stack = {i};
      while (!stack.empty()) {
        const std::size_t u = stack.back();
        stack.pop_back();
        for (std::size_t j = 0; j < C.size(); ++j)
          if (group[j] < 0 && C[j].fg >= a.foreground_fraction && (C[j].c - C[u].c).norm() <= a.group_m) {
            group[j] = groups;
            stack.push_back(j);
          }
      }
      ++groups;
    }
    auto& B = blobs[k];
    B.assign(static_cast<std::size_t>(groups), Blob{});
    for (std::size_t i = 0; i < C.size(); ++i)
      if (group[i] >= 0) B[static_cast<std::size_t>(group[i])].cands.push_back(i);
    for (auto& b : B) {
      for (std::size_t i : b.cands) b.c += C[i].c;
      b.c /= static_cast<double>(b.cands.size());
      for (std::size_t i : b.cands)
        for (std::size_t j : b.cands) b.extent = std::max(b.extent, (C[i].c - C[j].c).norm());
    }
    // greedy association with the open tracks
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      if (!tracks[t].open) continue;
      for (std::size_t j = 0; j < B.size(); ++j) {
        const double d = (tracks[t].last - B[j].c).norm();
        if (d <= a.link_m) pairs.emplace_back(d, t, j);
      }
    }
    std::sort(pairs.begin(), pairs.end());
    std::vector<char> tused(tracks.size(), 0);
    for (const auto& [d, t, j] : pairs) {
      if (tused[t] || B[j].track >= 0) continue;
      tused[t] = 1;
      B[j].track = static_cast<int>(t);
    }
    for (std::size_t t = 0; t < tracks.size(); ++t)
      if (tracks[t].open && !tused[t] && ++tracks[t].missed > a.max_missed) tracks[t].open = false;
    for (auto& b : B) {
      if (b.track < 0) {
        b.track = static_cast<int>(tracks.size());
        tracks.emplace_back();
      }
      Track& t = tracks[static_cast<std::size_t>(b.track)];
      t.last = b.c;
      t.missed = 0;
      ++t.scans;
      t.obs.push_back({k, static_cast<std::size_t>(&b - B.data()),
                       std::chrono::duration<double>(scans[k].header.stamp.time_since_epoch()).count(), b.c});
      t.lo = t.lo.cwiseMin(b.c);
      t.hi = t.hi.cwiseMax(b.c);
    }
  }

  // 4.-5. labels: person blobs = blobs of person tracks near motion
  std::vector<std::vector<char>> moving(scans.size());
  for (std::size_t k = 0; k < scans.size(); ++k) moving[k].assign(blobs[k].size(), 0);
  for (const Track& tr : tracks) {
    if (tr.scans < a.min_scans || (tr.hi - tr.lo).norm() < a.min_travel_m) continue;
    const auto& O = tr.obs;
    for (std::size_t i = 0; i < O.size(); ++i) {
      Eigen::Vector2d lo = O[i].c, hi = O[i].c;
      for (std::size_t j = i; j-- > 0 && O[i].t - O[j].t <= a.motion_window_s;) {
        lo = lo.cwiseMin(O[j].c);
        hi = hi.cwiseMax(O[j].c);
      }
      for (std::size_t j = i + 1; j < O.size() && O[j].t - O[i].t <= a.motion_window_s; ++j) {
        lo = lo.cwiseMin(O[j].c);
        hi = hi.cwiseMax(O[j].c);
      }
      moving[O[i].scan][O[i].blob] = (hi - lo).norm() >= a.motion_min_m ? 1 : 0;
    }
  }
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const auto& C = cands[k];
    std::vector<int> label(C.size(), 0), track(C.size(), -1);
    for (std::size_t i = 0; i < C.size(); ++i)
      if (C[i].fg > a.background_fraction) label[i] = -1;
    for (std::size_t j = 0; j < blobs[k].size(); ++j) {
      const Blob& b = blobs[k][j];
      const bool is_person = moving[k][j] && b.extent <= a.max_blob_extent_m;
      for (std::size_t i : b.cands) {
        track[i] = b.track;
        label[i] = !is_person ? -1 : (b.cands.size() == 1 && C[i].width >= a.two_leg_width_m ? 2 : 1);
      }
    }
    for (std::size_t i = 0; i < C.size(); ++i)
      out.push_back({k, C[i].c, label[i], C[i].points, C[i].width, track[i]});
  }
  return out;
}

}  // namespace att::core::people
