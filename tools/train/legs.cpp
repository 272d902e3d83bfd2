// attention-train legs: rebuilds the shipped leg classifier (config/models/legs.yaml)
// from leg_tracker's annotated bags. Training set: positive_{1,2,3,4,6}_extracted.bag
// (segments near an annotation = legs, segments far from every annotation = not legs)
// and every scan of negative_2.bag (all segments = not legs). positive_7 is held out
// for `attention-eval legs` and never read here. Deterministic for a given --seed.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/bind/people.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/leg_evaluation.hpp"
#include "drivers/replay/annotated_scans.hpp"
#include "tools/common/cli.hpp"
#include "tools/train/commands.hpp"

namespace att::train {

namespace {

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
               "  --positive-weight W   class prior of legs vs non-legs (default 3)\n"
               "  --train-bags LIST     which positive_N bags to train on (default 1,2,3,4,6)\n"
               "  --no-positive-bag-negatives  take negatives only from negative_2.bag, not from the\n"
               "                        unannotated segments of the positive bags\n\n"
               "Prints a JSON summary on stdout, progress on stderr.\n",
               ATT_LEGS_DATA_DIR, ATT_LEGS_MODEL);
}

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::size_t i = 0;
  while (i < s.size()) {
    std::size_t j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    out.push_back(std::stoi(s.substr(i, j - i)));
    i = j + 1;
  }
  return out;
}

}  // namespace

int legs(int argc, char** argv) {
  std::string data = ATT_LEGS_DATA_DIR, out = ATT_LEGS_MODEL, params_file;
  core::people::LegTrainParams tp;
  double pos_r = 0.15, ign_r = 0.3;
  std::vector<int> bags = {1, 2, 3, 4, 6};
  bool positive_bag_negatives = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--data") {
      data = val();
    } else if (a == "--out") {
      out = val();
    } else if (a == "--params") {
      params_file = val();
    } else if (a == "--trees") {
      tp.trees = std::stoi(val());
    } else if (a == "--depth") {
      tp.max_depth = std::stoi(val());
    } else if (a == "--min-samples") {
      tp.min_sample_count = std::stoi(val());
    } else if (a == "--seed") {
      tp.seed = std::stoull(val());
    } else if (a == "--positive-radius") {
      pos_r = std::stod(val());
    } else if (a == "--ignore-radius") {
      ign_r = std::stod(val());
    } else if (a == "--positive-weight") {
      tp.positive_weight = std::stod(val());
    } else if (a == "--no-positive-bag-negatives") {
      positive_bag_negatives = false;
    } else if (a == "--train-bags") {
      bags = parse_list(val());
    } else {
      std::fprintf(stderr, "attention-train legs: error: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  for (int b : bags)
    if (b == 7) throw std::runtime_error("positive_7 is the held-out validation bag; do not train on it");

  core::people::LegDetectorParams p;
  if (!params_file.empty()) {
    config::Reader r(config::load_yaml_file(params_file), params_file);
    config::read(r, p);
    r.finish();
  }

  std::vector<core::people::LegFeatures> x;
  std::vector<int> y;
  std::vector<core::people::LegCandidate> cands;
  std::vector<Eigen::Vector2d> centroids;
  long pos = 0, neg_pos_bags = 0, ignored = 0, neg_bag = 0, scans = 0, annotations = 0;
  for (int b : bags) {
    const std::string path = data + "/positive_" + std::to_string(b) + "_extracted.bag";
    const auto frames = drivers::replay::load_annotated_scans(path);
    tools::Progress prog("features " + path, frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      core::people::extract_leg_candidates(p, frames[k].scan, cands);
      centroids.clear();
      for (const auto& c : cands) centroids.push_back(c.centroid_m);
      const auto labels = core::people::label_points(centroids, frames[k].annotations_m, pos_r, ign_r);
      for (std::size_t i = 0; i < cands.size(); ++i) {
        if (labels[i] < 0 || (labels[i] == 0 && !positive_bag_negatives)) {
          ++ignored;
          continue;
        }
        x.push_back(cands[i].features);
        y.push_back(labels[i]);
        (labels[i] ? pos : neg_pos_bags) += 1;
      }
      annotations += static_cast<long>(frames[k].annotations_m.size());
      ++scans;
      prog.update(k + 1);
    }
    prog.done();
  }
  const std::string negative = data + "/negative_2.bag";
  const auto neg_scans = drivers::replay::load_scans(negative);
  for (const auto& s : neg_scans) {
    core::people::extract_leg_candidates(p, s, cands);
    for (const auto& c : cands) {
      x.push_back(c.features);
      y.push_back(0);
      ++neg_bag;
    }
  }
  std::fprintf(stderr, "attention-train legs: %ld scans, %ld annotations; %ld leg segments, %ld other segments in "
                       "positive bags (%ld ambiguous left out), %ld segments from %zu negative scans; training...\n",
               scans, annotations, pos, neg_pos_bags, ignored, neg_bag, neg_scans.size());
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
    tp_ += d && y[i] == 1;
    fp_ += d && y[i] == 0;
    fn_ += !d && y[i] == 1;
  }
  core::people::save_leg_model(*model, out);
  std::fprintf(stderr, "attention-train legs: wrote %s\n", out.c_str());
  std::printf("{\"model\": \"%s\", \"feature_version\": %d, \"trees\": %d, \"max_depth\": %d, \"seed\": %llu, "
              "\"train_bags\": [",
              out.c_str(), core::people::kLegFeatureVersion, tp.trees, tp.max_depth,
              static_cast<unsigned long long>(tp.seed));
  for (std::size_t i = 0; i < bags.size(); ++i) std::printf("%s%d", i ? ", " : "", bags[i]);
  std::printf("], \"scans\": %ld, \"annotations\": %ld, \"positives\": %ld, \"negatives\": %ld, \"ignored\": %ld, "
              "\"train_precision\": %.4f, \"train_recall\": %.4f}\n",
              scans + static_cast<long>(neg_scans.size()), annotations, pos, neg_pos_bags + neg_bag, ignored,
              tp_ + fp_ ? static_cast<double>(tp_) / static_cast<double>(tp_ + fp_) : 1.0,
              tp_ + fn_ ? static_cast<double>(tp_) / static_cast<double>(tp_ + fn_) : 0.0);
  return 0;
}

}  // namespace att::train
