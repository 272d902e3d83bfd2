// attention-train legs: rebuilds the shipped leg classifier (config/models/legs.yaml)
// from leg_tracker's annotated bags. Training set: positive_{1,2,3,4,6}_extracted.bag
// (segments near an annotation = legs, segments far from every annotation = not legs)
// and every scan of negative_2.bag (all segments = not legs). positive_7 is held out
// for `attention-eval legs` and never read here. Deterministic for a given --seed.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "config/bind/people.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/leg_detector_augment.hpp"
#include "core/people/leg_evaluation.hpp"
#include "drivers/replay/annotated_scans.hpp"
#include "tools/common/cli.hpp"
#include "tools/train/leg_cv.hpp"
#include "tools/train/leg_labels.hpp"
#include "tools/train/commands.hpp"

namespace att::train {

namespace {

// Defaults = the shipped model (two classes, no augmentation). The two-leg class with
// near-range augmentation (--two-leg-width 0.25 --recede 0,-0.5,-1 --recede-min-range 0
// --positive-weight 1.5 --recede-negatives) validated better (positives 1-4 -> positive_6)
// but not on held-out positive_7, and it doubled the model: tried and dropped
// (docs/eval/legs.md).
constexpr const char* kDefaultRecede = "";
constexpr double kDefaultRecedeMinRange = 4.0;
constexpr double kDefaultPositiveWeight = 3.0;
constexpr double kDefaultTwoLegWidth = 0.0;
constexpr const char* kDefaultLabelBags = "";

void usage(FILE* f) {
  std::fprintf(f,
               "usage: attention-train legs [--data DIR] [--out FILE] [--params YAML] [--trees N] [--depth N]\n"
               "                            [--seed N] [--positive-radius M] [--ignore-radius M]\n"
               "                            [--positive-weight W] [--train-bags 1,2,3,4,6]\n\n"
               "Trains the random-forest leg classifier on leg_tracker's annotated bags and writes it\n"
               "(OpenCV FileStorage; .yaml, .xml, optionally .gz). positive_7 is never used (held out).\n\n"
               "  --data DIR            folder with positive_N_extracted.bag and negative_2.bag\n"
               "                        (default %s)\n"
               "  --out FILE            model to write (default %s)\n"
               "  --params YAML         a YAML map of leg detector parameters (keys of people.legs)\n"
               "  --trees N             number of trees (default 30)\n"
               "  --depth N             maximum tree depth (default 14)\n"
               "  --min-samples N       do not split nodes with fewer samples (default 10)\n"
               "  --seed N              random seed (default 42)\n"
               "  --positive-radius M   segments within M of an annotation are legs (default 0.15)\n"
               "  --ignore-radius M     segments between the two radii are left out (default 0.3)\n"
               "  --positive-weight W   class prior of legs vs non-legs (default %.1f)\n"
               "  --train-bags LIST     which positive_N bags to train on (default 1,2,3,4,6)\n"
               "  --label-bags LIST     also train on these recordings with `attention-train annotate-legs` labels:\n"
               "                        NAME[:FIRST-LAST] reads DIR/NAME.bag and DIR/labels/NAME.csv (scans FIRST..LAST\n"
               "                        only); candidates labelled there are legs / two-leg segments / left out,\n"
               "                        all others background (default %s; '' = none)\n"
               "  --negative-scans A-B  of negative_2.bag use only scans A..B (time order, all topics; default all;\n"
               "                        attention-eval legs --negative-scans counts false detections on the others)\n"
               "  --label-max-range M   of the labelled recordings' legs use only those nearer than M (default: all)\n"
               "  --no-positive-bag-negatives  take negatives only from negative_2.bag, not from the\n"
               "                        unannotated segments of the positive bags\n"
               "  --recede LIST         range augmentation: every training scan of the positive bags is\n"
               "                        also re-sampled as seen from each of these offsets (m) behind the\n"
               "                        scanner (negative: nearer; core/people/leg_detector_augment.hpp);\n"
               "                        default %s, '' = off\n"
               "  --recede-min-range M  of the re-sampled scans keep only segments at least M away (default %.1f)\n"
               "  --recede-negatives    re-sample negative_2.bag's scans the same way\n"
               "  --scales LIST         scale the recorded surfaces by each of these about the scanner before\n"
               "                        re-sampling (every offset x every scale; default 1)\n"
               "  --spread LIST         also add every positive-bag scan with, in each annotated leg pair\n"
               "                        (< 0.45 m apart), the farther leg moved away from the other by each\n"
               "                        of these (m), re-sampled (a lower scan plane sees walkers' legs\n"
               "                        farther apart)\n"
               "  --recede-increment-deg D  angular step of the re-sampled scans (default: the bag's 0.352;\n"
               "                        0.25 = a UTM-30LX, then resampled to the reference grid as in use)\n"
               "  --two-leg-width M     a third class: an annotated leg whose segment is at least M wide is\n"
               "                        \"two legs in one segment\" (both legs touching, or a coat over both;\n"
               "                        default %.2f = off, the two-class model)\n"
               "  --two-leg-weight W    class prior of two-leg segments vs non-legs (default %.1f)\n"
               "  --features-csv FILE   also write every training row (source real/receded, label, features,\n"
               "                        training-set score)\n"
               "  --cv                  leave-one-bag-out cross-validation instead of writing a model: each\n"
               "                        training bag in turn (and a time block of negative_2) is held out and\n"
               "                        scored by a model trained on the rest; JSON per fold and pooled\n"
               "                        (precision / recall at 0.15 m, false detections per unseen negative scan)\n"
               "  --cv-csv FILE         with --cv: the out-of-fold rows (bag, label, features, score)\n"
               "  --drop-features LIST  with --cv: feature indices (LegFeature order) set to 0 everywhere\n\n"
               "Prints a JSON summary on stdout, progress on stderr.\n",
               ATT_LEGS_DATA_DIR, ATT_LEGS_MODEL, kDefaultPositiveWeight, kDefaultLabelBags, kDefaultRecede, kDefaultRecedeMinRange,
               kDefaultTwoLegWidth, kDefaultPositiveWeight);
}

// "a,b,c" -> {a, b, c}; parse(text) converts one item.
template <class T, class Parse>
std::vector<T> parse_csv_items(const std::string& s, Parse parse) {
  std::vector<T> out;
  std::size_t i = 0;
  while (i < s.size()) {
    std::size_t j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    out.push_back(parse(s.substr(i, j - i)));
    i = j + 1;
  }
  return out;
}

// option names the option (or the default) that s is the value of, for the error on a bad number.
std::vector<double> parse_doubles(const std::string& s, const std::string& option) {
  return parse_csv_items<double>(s, [&](const std::string& x) { return tools::ArgCursor::parse_real(option, x); });
}

std::vector<std::string> parse_strings(const std::string& s) {
  return parse_csv_items<std::string>(s, [](const std::string& x) { return x; });
}

std::vector<int> parse_list(const std::string& s, const std::string& option) {
  return parse_csv_items<int>(s, [&](const std::string& x) { return tools::ArgCursor::parse_int(option, x); });
}

}  // namespace

int legs(int argc, char** argv) {
  std::string data = ATT_LEGS_DATA_DIR, out = ATT_LEGS_MODEL, params_file, features_csv;
  core::people::LegTrainParams tp;
  tp.positive_weight = tp.two_leg_weight = kDefaultPositiveWeight;
  double pos_r = 0.15, ign_r = 0.3;
  std::vector<int> bags = {1, 2, 3, 4, 6};
  bool positive_bag_negatives = true, recede_negatives = false;
  double two_leg_width = kDefaultTwoLegWidth;
  std::vector<double> recede = parse_doubles(kDefaultRecede, "--recede (default)");
  double recede_min_range = kDefaultRecedeMinRange, recede_increment_deg = 0.0;
  std::vector<double> scales = {1.0}, spread;
  std::vector<std::string> label_bags = parse_strings(kDefaultLabelBags);
  double label_max_range = 1e9;
  long neg_first = 0, neg_last = -1;
  bool cv = false;
  std::string cv_csv;
  std::vector<int> drop;
  for (tools::ArgCursor args(argc, argv); args.next();) {
    const std::string& a = args.option();
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--data") {
      data = args.value();
    } else if (a == "--out") {
      out = args.value();
    } else if (a == "--params") {
      params_file = args.value();
    } else if (a == "--trees") {
      tp.trees = args.integer();
    } else if (a == "--depth") {
      tp.max_depth = args.integer();
    } else if (a == "--min-samples") {
      tp.min_sample_count = args.integer();
    } else if (a == "--seed") {
      tp.seed = args.u64();
    } else if (a == "--positive-radius") {
      pos_r = args.real();
    } else if (a == "--ignore-radius") {
      ign_r = args.real();
    } else if (a == "--positive-weight") {
      tp.positive_weight = args.real();
    } else if (a == "--no-positive-bag-negatives") {
      positive_bag_negatives = false;
    } else if (a == "--two-leg-width") {
      two_leg_width = args.real();
    } else if (a == "--two-leg-weight") {
      tp.two_leg_weight = args.real();
    } else if (a == "--cv") {
      cv = true;
    } else if (a == "--cv-csv") {
      cv_csv = args.value();
    } else if (a == "--drop-features") {
      drop = parse_list(args.value(), a);
    } else if (a == "--features-csv") {
      features_csv = args.value();
    } else if (a == "--recede") {
      recede = parse_doubles(args.value(), a);
    } else if (a == "--spread") {
      spread = parse_doubles(args.value(), a);
    } else if (a == "--scales") {
      scales = parse_doubles(args.value(), a);
    } else if (a == "--recede-increment-deg") {
      recede_increment_deg = args.real();
    } else if (a == "--recede-min-range") {
      recede_min_range = args.real();
    } else if (a == "--recede-negatives") {
      recede_negatives = true;
    } else if (a == "--negative-scans") {
      std::tie(neg_first, neg_last) = args.range();
    } else if (a == "--label-max-range") {
      label_max_range = args.real();
    } else if (a == "--label-bags") {
      label_bags = parse_strings(args.value());
    } else if (a == "--train-bags") {
      bags = parse_list(args.value(), a);
    } else {
      std::fprintf(stderr, "attention-train legs: error: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  for (int k : drop)
    if (k < 0 || k >= core::people::kLegFeatureCount) throw std::runtime_error("--drop-features: no feature " + std::to_string(k));
  if (!drop.empty() && !cv) throw std::runtime_error("--drop-features is an ablation for --cv only");
  if (cv && bags.size() < 2) throw std::runtime_error("--cv needs at least two --train-bags (one is held out per fold)");
  for (int b : bags)
    if (b == 7) throw std::runtime_error("positive_7 is the held-out validation bag; do not train on it");

  core::people::LegDetectorParams p;
  if (!params_file.empty()) {
    config::Reader r(config::load_yaml_file(params_file), params_file);
    config::read(r, p);
    r.finish();
  }

  // The r-th range / scale combination of the augmentation (r < recede.size() * scales.size()).
  auto recede_params = [&](std::size_t r, std::uint64_t seed) {
    core::people::RecedeParams rp;
    rp.back_m = recede[r % recede.size()];
    // a negative offset moves the scanner forward: only what stays in front of it is seen
    rp.min_x_m = std::max(rp.min_x_m, rp.min_x_m - rp.back_m);
    rp.scale = scales[r / recede.size()];
    rp.link_m = p.segment_jump_m;
    rp.increment_rad = recede_increment_deg * 3.14159265358979323846 / 180.0;
    rp.seed = seed;
    return rp;
  };

  // Labels of one scan's candidates: not a leg, leg, two legs in one segment, ambiguous.
  auto label_candidates = [&](const std::vector<core::people::LegCandidate>& cs,
                              const std::vector<Eigen::Vector2d>& ann) {
    std::vector<Eigen::Vector2d> cen;
    std::vector<double> w;
    for (const auto& c : cs) {
      cen.push_back(c.centroid_m);
      w.push_back(c.width_m);
    }
    return core::people::label_two_leg_segments(cen, w, ann, pos_r, ign_r, two_leg_width);
  };
  std::vector<core::people::LegFeatures> x;
  std::vector<int> y;
  std::vector<char> augmented;  // per row: 1 = from a re-sampled (receded) scan
  std::vector<CvBag> cv_bags;   // --cv: the annotated bags' frames
  CvRows cv_rows;               // --cv: where each row came from (filled after the loops)
  std::vector<int> row_bag;     // per row, as CvRows::bag
  std::vector<long> row_neg_scan;
  std::vector<core::people::LegCandidate> cands;
  long two_legs = 0;
  long pos = 0, neg_pos_bags = 0, ignored = 0, neg_bag = 0, scans = 0, annotations = 0, aug_pos = 0, aug_neg = 0;
  for (int b : bags) {
    const std::string path = data + "/positive_" + std::to_string(b) + "_extracted.bag";
    const auto frames = drivers::replay::load_annotated_scans(path);
    const auto bag_index = static_cast<int>(cv_bags.size());
    if (cv) cv_bags.push_back({"positive_" + std::to_string(b), frames});
    tools::Progress prog("features " + path, frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      core::people::extract_leg_candidates(p, frames[k].scan, cands);
      const auto labels = label_candidates(cands, frames[k].annotations_m);
      for (std::size_t i = 0; i < cands.size(); ++i) {
        if (labels[i] < 0 || (labels[i] == 0 && !positive_bag_negatives)) {
          ++ignored;
          continue;
        }
        x.push_back(cands[i].features);
        y.push_back(labels[i]);
        augmented.push_back(0);
        (labels[i] == 2 ? two_legs : labels[i] ? pos : neg_pos_bags) += 1;
      }
      // Range augmentation: the same scan seen from farther back; annotations move with it.
      for (std::size_t r = 0; r < recede.size() * scales.size(); ++r) {
        const core::people::RecedeParams rp =
            recede_params(r, (static_cast<std::uint64_t>(b) << 40) ^ (static_cast<std::uint64_t>(k) << 8) ^ r);
        const hal::LaserScan far = core::people::recede_scan(frames[k].scan, rp);
        core::people::extract_leg_candidates(p, far, cands);
        std::vector<Eigen::Vector2d> ann;
        for (const auto& a : frames[k].annotations_m)
          if (a.x() >= rp.min_x_m) ann.emplace_back(rp.scale * a.x() + rp.back_m, rp.scale * a.y());
        const auto lab = label_candidates(cands, ann);
        for (std::size_t i = 0; i < cands.size(); ++i) {
          if (lab[i] < 0 || cands[i].centroid_m.norm() < recede_min_range) continue;
          if (lab[i] == 0 && !positive_bag_negatives) continue;
          x.push_back(cands[i].features);
          y.push_back(lab[i]);
          augmented.push_back(1);
          (lab[i] ? aug_pos : aug_neg) += 1;
        }
      }
      // Pair-spread augmentation: in each annotated pair (< 0.45 m apart) the leg farther
      // from the scanner moves away from the other by each offset.
      for (std::size_t r = 0; r < spread.size(); ++r) {
        const auto& A = frames[k].annotations_m;
        core::people::RecedeParams rp;
        rp.back_m = 0.0;
        rp.link_m = p.segment_jump_m;
        rp.min_x_m = -1e9;
        rp.seed = (std::uint64_t{77} << 48) ^ (static_cast<std::uint64_t>(b) << 40) ^ (static_cast<std::uint64_t>(k) << 8) ^ r;
        std::vector<Eigen::Vector2d> ann = A;
        for (std::size_t i = 0; i < A.size(); ++i)
          for (std::size_t j = i + 1; j < A.size(); ++j) {
            const double d = (A[i] - A[j]).norm();
            if (d >= 0.45 || d < 1e-6) continue;
            const std::size_t mv = A[j].norm() > A[i].norm() ? j : i, st = mv == j ? i : j;
            core::people::RecedeParams::Move m;
            m.centre_m = A[mv];
            m.radius_m = std::min(0.15, 0.55 * d);
            m.offset_m = spread[r] * (A[mv] - A[st]) / d;
            rp.moves.push_back(m);
            ann[mv] = A[mv] + m.offset_m;
          }
        if (rp.moves.empty()) continue;
        core::people::extract_leg_candidates(p, core::people::recede_scan(frames[k].scan, rp), cands);
        const auto lab = label_candidates(cands, ann);
        for (std::size_t i = 0; i < cands.size(); ++i) {
          if (lab[i] < 0 || (lab[i] == 0 && !positive_bag_negatives)) continue;
          x.push_back(cands[i].features);
          y.push_back(lab[i]);
          augmented.push_back(2);
          (lab[i] ? aug_pos : aug_neg) += 1;
        }
      }
      annotations += static_cast<long>(frames[k].annotations_m.size());
      ++scans;
      prog.update(k + 1);
    }
    prog.done();
    row_bag.resize(x.size(), bag_index);
    row_neg_scan.resize(x.size(), -1);
  }
  // Recordings labelled by annotate-legs: the nearest labelled row within the positive
  // radius gives the label, any row within the ignore radius leaves the candidate out.
  long label_pos = 0, label_two = 0, label_neg = 0, label_scans = 0;
  for (const auto& spec : label_bags) {
    const tools::LabelledBag lb = tools::load_labelled_bag(data, spec);
    tools::Progress prog("features " + lb.name, lb.scans.size());
    for (std::size_t k = 0; k < lb.scans.size(); ++k) {
      if (!lb.used(k)) continue;
      ++label_scans;
      core::people::extract_leg_candidates(p, lb.scans[k], cands);
      for (const auto& c : cands) {
        double best = 1e9, any = 1e9;
        int lab = 0;
        for (const auto& [pos_m, l] : lb.rows[k]) {
          const double d = (pos_m - c.centroid_m).norm();
          any = std::min(any, d);
          if (d < best && d <= pos_r) {
            best = d;
            lab = l;
          }
        }
        if (lab == 0 && any <= ign_r) lab = -1;
        if (lab > 0 && c.centroid_m.norm() >= label_max_range) lab = -1;
        if (lab < 0) {
          ++ignored;
          continue;
        }
        if (lab == core::people::kTwoLegs && !(two_leg_width > 0)) lab = core::people::kLeg;
        x.push_back(c.features);
        y.push_back(lab);
        augmented.push_back(3);
        (lab == 2 ? label_two : lab ? label_pos : label_neg) += 1;
      }
      prog.update(k + 1);
    }
    prog.done();
  }
  row_bag.resize(x.size(), -1);
  row_neg_scan.resize(x.size(), -1);
  if (!label_bags.empty())
    std::fprintf(stderr, "attention-train legs: labelled recordings: %ld scans, %ld leg, %ld two-leg, %ld other segments\n",
                 label_scans, label_pos, label_two, label_neg);
  const std::string negative = data + "/negative_2.bag";
  const auto neg_scans = drivers::replay::load_scans(negative);
  for (std::size_t k = 0; k < neg_scans.size(); ++k) {
    if (static_cast<long>(k) < neg_first || (neg_last >= 0 && static_cast<long>(k) > neg_last)) continue;
    const auto& s = neg_scans[k];
    core::people::extract_leg_candidates(p, s, cands);
    for (const auto& c : cands) {
      x.push_back(c.features);
      y.push_back(0);
      augmented.push_back(4);
      row_bag.push_back(-2);
      row_neg_scan.push_back(static_cast<long>(k));
      ++neg_bag;
    }
    if (!recede_negatives) continue;
    for (std::size_t r = 0; r < recede.size() * scales.size(); ++r) {
      const core::people::RecedeParams rp =
          recede_params(r, (std::uint64_t{99} << 40) ^ (static_cast<std::uint64_t>(k) << 8) ^ r);
      core::people::extract_leg_candidates(p, core::people::recede_scan(s, rp), cands);
      for (const auto& c : cands) {
        if (c.centroid_m.norm() < recede_min_range) continue;
        x.push_back(c.features);
        y.push_back(0);
        augmented.push_back(1);
        row_bag.push_back(-2);
        row_neg_scan.push_back(static_cast<long>(k));
        ++aug_neg;
      }
    }
  }
  std::fprintf(stderr, "attention-train legs: range augmentation: %ld leg and %ld other segments\n", aug_pos, aug_neg);
  std::fprintf(stderr, "attention-train legs: %ld scans, %ld annotations; %ld leg segments, %ld two-leg segments, %ld "
                       "other segments in positive bags (%ld ambiguous left out), %ld segments from %zu negative scans; "
                       "training...\n",
               scans, annotations, pos, two_legs, neg_pos_bags, ignored, neg_bag, neg_scans.size());
  if (cv) {
    CvSettings cs;
    cs.detector = p;
    cs.train = tp;
    cs.negative_scans = static_cast<long>(neg_scans.size());
    cs.positive_radius_m = pos_r;
    cs.ignore_radius_m = ign_r;
    cs.csv = cv_csv;
    cs.drop = drop;
    for (auto& r : x)
      for (int k : drop) r[static_cast<std::size_t>(k)] = 0.f;
    cv_rows.x = std::move(x);
    cv_rows.y = std::move(y);
    cv_rows.bag = std::move(row_bag);
    cv_rows.neg_scan = std::move(row_neg_scan);
    leg_cross_validation(cs, cv_bags, cv_rows);
    return 0;
  }
  const auto model = core::people::train_leg_model(x, y, tp);

  // Training-set fit (optimistic by construction; the held-out figures come from eval).
  const core::people::LegDetector det(p, model);
  std::vector<double> scores;
  std::vector<core::people::LegCandidate> all(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) all[i].features = x[i];
  det.score(all, scores);
  long tp_ = 0, fp_ = 0, fn_ = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const bool d = scores[i] >= p.confidence_threshold;
    tp_ += d && y[i] >= 1;
    fp_ += d && y[i] == 0;
    fn_ += !d && y[i] >= 1;
  }
  if (!features_csv.empty()) {
    std::ofstream f(features_csv);
    if (!f) throw std::runtime_error("cannot write '" + features_csv + "'");
    f << "source,label,points,std_centroid,mean_dev_median,jump_prev,jump_next,width,linearity,circularity,radius,"
         "boundary_length,boundary_regularity,mean_curvature,mean_angular_diff,range,score\n";
    for (std::size_t i = 0; i < x.size(); ++i) {
      f << (augmented[i] == 4 ? "negative_bag" : augmented[i] == 3 ? "labelled" : augmented[i] == 2 ? "spread" : augmented[i] ? "receded" : "real") << ',' << y[i];
      for (float v : x[i]) f << ',' << v;
      f << ',' << scores[i] << '\n';
    }
  }
  core::people::save_leg_model(*model, out);
  std::fprintf(stderr, "attention-train legs: wrote %s\n", out.c_str());
  std::printf("{\"model\": \"%s\", \"feature_version\": %d, \"trees\": %d, \"max_depth\": %d, \"seed\": %llu, "
              "\"two_leg_class\": %s, \"two_leg_segments\": %ld, \"train_bags\": [",
              out.c_str(), core::people::kLegFeatureVersion, tp.trees, tp.max_depth,
              static_cast<unsigned long long>(tp.seed), two_leg_width > 0 ? "true" : "false", two_legs);
  for (std::size_t i = 0; i < bags.size(); ++i) std::printf("%s%d", i ? ", " : "", bags[i]);
  std::printf("], \"scans\": %ld, \"annotations\": %ld, \"positives\": %ld, \"negatives\": %ld, \"ignored\": %ld, "
              "\"augmented_positives\": %ld, \"augmented_negatives\": %ld, \"labelled_scans\": %ld, "
              "\"labelled_positives\": %ld, \"labelled_negatives\": %ld, "
              "\"train_precision\": %.4f, \"train_recall\": %.4f}\n",
              scans + static_cast<long>(neg_scans.size()), annotations, pos, neg_pos_bags + neg_bag, ignored, aug_pos,
              aug_neg, label_scans, label_pos + label_two, label_neg,
              tp_ + fp_ ? static_cast<double>(tp_) / static_cast<double>(tp_ + fp_) : 1.0,
              tp_ + fn_ ? static_cast<double>(tp_) / static_cast<double>(tp_ + fn_) : 0.0);
  return 0;
}

}  // namespace att::train
