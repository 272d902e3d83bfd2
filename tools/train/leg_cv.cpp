#include "tools/train/leg_cv.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include "core/people/leg_evaluation.hpp"
#include "tools/common/cli.hpp"

namespace att::train {

namespace {

struct Curve {
  double threshold, precision, recall, false_per_scan;
};

/// Precision / recall on the frames and false detections per negative scan at every
/// threshold of a 0.01 grid (vote fractions of a 30-tree forest fall on 1/30 steps).
std::vector<Curve> curve(const std::vector<core::people::ScoredFrame>& frames, const std::vector<double>& neg_scores,
                         long neg_scans) {
  std::vector<Curve> out;
  for (int k = 1; k <= 99; ++k) {
    const double t = k / 100.0;
    const auto pr = core::people::evaluate_at(frames, t, 0.15);
    const auto fp = std::count_if(neg_scores.begin(), neg_scores.end(), [&](double s) { return s >= t; });
    out.push_back({t, pr.precision, pr.recall, neg_scans ? static_cast<double>(fp) / static_cast<double>(neg_scans) : 0.0});
  }
  return out;
}

}  // namespace

void leg_cross_validation(const CvSettings& s, const std::vector<CvBag>& bags, const CvRows& rows) {
  const auto nf = static_cast<long>(bags.size());
  if (nf < 2) throw std::runtime_error("--cv needs at least two training bags");
  auto block = [&](long scan) { return scan * nf / std::max(1L, s.negative_scans); };
  std::ofstream csv;
  if (!s.csv.empty()) {
    csv.open(s.csv);
    if (!csv) throw std::runtime_error("cannot write '" + s.csv + "'");
    csv << "bag,label,points,std_centroid,mean_dev_median,jump_prev,jump_next,width,linearity,circularity,radius,"
           "boundary_length,boundary_regularity,mean_curvature,mean_angular_diff,range,score\n";
  }
  std::vector<core::people::ScoredFrame> all_frames;
  std::vector<double> all_neg;
  std::printf("{\"folds\": [");
  for (long f = 0; f < nf; ++f) {
    std::vector<core::people::LegFeatures> x;
    std::vector<int> y;
    std::vector<double> neg_x_scores;
    std::vector<core::people::LegCandidate> neg_rows;
    for (std::size_t i = 0; i < rows.x.size(); ++i) {
      const bool held = rows.bag[i] == f || (rows.bag[i] == -2 && block(rows.neg_scan[i]) == f);
      if (!held) {
        x.push_back(rows.x[i]);
        y.push_back(rows.y[i]);
      } else if (rows.bag[i] == -2) {
        core::people::LegCandidate c;
        c.features = rows.x[i];
        neg_rows.push_back(c);
      }
    }
    std::fprintf(stderr, "attention-train legs --cv: fold %ld/%ld (hold out %s): training on %zu rows\n", f + 1, nf,
                 bags[static_cast<std::size_t>(f)].name.c_str(), x.size());
    const core::people::LegDetector det(s.detector, core::people::train_leg_model(x, y, s.train));
    std::vector<double> ns;
    det.score(neg_rows, ns);
    long neg_scans_f = 0;
    for (long k = 0; k < s.negative_scans; ++k) neg_scans_f += block(k) == f ? 1 : 0;
    std::vector<core::people::ScoredFrame> frames;
    std::vector<core::people::LegCandidate> cands;
    for (const auto& fr : bags[static_cast<std::size_t>(f)].frames) {
      core::people::extract_leg_candidates(s.detector, fr.scan, cands);
      for (auto& c : cands)
        for (int k : s.drop) c.features[static_cast<std::size_t>(k)] = 0.f;
      core::people::ScoredFrame sf;
      for (const auto& c : cands) sf.candidates_m.push_back(c.centroid_m);
      det.score(cands, sf.scores);
      sf.annotations_m = fr.annotations_m;
      if (csv) {
        const auto lab = core::people::label_points(sf.candidates_m, fr.annotations_m, s.positive_radius_m, s.ignore_radius_m);
        for (std::size_t i = 0; i < cands.size(); ++i) {
          csv << bags[static_cast<std::size_t>(f)].name << ',' << lab[i];
          for (float v : cands[i].features) csv << ',' << v;
          csv << ',' << sf.scores[i] << '\n';
        }
      }
      frames.push_back(std::move(sf));
    }
    if (csv)
      for (std::size_t i = 0; i < neg_rows.size(); ++i) {
        csv << "negative_2,0";
        for (float v : neg_rows[i].features) csv << ',' << v;
        csv << ',' << ns[i] << '\n';
      }
    const auto at = core::people::evaluate_at(frames, s.detector.confidence_threshold, 0.15);
    const double ap = core::people::precision_recall_curve(frames, 0.15).average_precision;
    const auto fp = std::count_if(ns.begin(), ns.end(), [&](double v) { return v >= s.detector.confidence_threshold; });
    std::printf("%s{\"bag\": \"%s\", \"precision\": %.4f, \"recall\": %.4f, \"ap\": %.4f, \"negative_scans\": %ld, "
                "\"false_per_scan\": %.4f}",
                f ? ", " : "", bags[static_cast<std::size_t>(f)].name.c_str(), at.precision, at.recall, ap, neg_scans_f,
                neg_scans_f ? static_cast<double>(fp) / static_cast<double>(neg_scans_f) : 0.0);
    all_frames.insert(all_frames.end(), std::make_move_iterator(frames.begin()), std::make_move_iterator(frames.end()));
    all_neg.insert(all_neg.end(), ns.begin(), ns.end());
  }
  const auto c = curve(all_frames, all_neg, s.negative_scans);
  const double ap = core::people::precision_recall_curve(all_frames, 0.15).average_precision;
  // The operating points the targets name: the most recall at precision >= 0.9, and at
  // no more than 0.32 / 0.5 false detections per unseen negative scan.
  auto best = [&](auto ok) {
    const Curve* b = nullptr;
    for (const auto& p : c)
      if (ok(p) && (!b || p.recall > b->recall)) b = &p;
    return b;
  };
  const Curve* at_p90 = best([](const Curve& p) { return p.precision >= 0.9; });
  const Curve* at_f032 = best([](const Curve& p) { return p.false_per_scan <= 0.32; });
  const Curve* at_f050 = best([](const Curve& p) { return p.false_per_scan <= 0.5; });
  auto point = [](const char* name, const Curve* p) {
    if (!p) {
      std::printf(", \"%s\": null", name);
      return;
    }
    std::printf(", \"%s\": {\"threshold\": %.2f, \"precision\": %.4f, \"recall\": %.4f, \"false_per_scan\": %.4f}", name,
                p->threshold, p->precision, p->recall, p->false_per_scan);
  };
  std::printf("], \"pooled\": {\"ap\": %.4f", ap);
  for (const auto& p : c)
    if (std::abs(p.threshold - s.detector.confidence_threshold) < 1e-9) point("at_threshold", &p);
  point("best_recall_at_precision_0.9", at_p90);
  point("best_recall_at_false_0.32", at_f032);
  point("best_recall_at_false_0.5", at_f050);
  std::printf(", \"curve\": [");
  for (std::size_t i = 4; i < c.size(); i += 5)
    std::printf("%s[%.2f, %.4f, %.4f, %.4f]", i > 4 ? ", " : "", c[i].threshold, c[i].precision, c[i].recall,
                c[i].false_per_scan);
  std::printf("]}}\n");
}

}  // namespace att::train
