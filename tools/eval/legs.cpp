// attention-eval legs: the leg detector on held-out annotated scans (leg_tracker's
// positive_7_extracted.bag, never trained on) and on a bag without people
// (negative_2.bag, all three scanners).
//   - precision and recall at the detector's threshold, and average precision over
//     all thresholds, with a detection matching an annotation within 0.15 m and,
//     separately, within 0.3 m (one-to-one, greedy by distance);
//   - false detections per scan on the negative bag.
// Text or JSON (--json) on stdout; progress on stderr.
#include <chrono>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/bind/people.hpp"
#include "core/people/leg_detector.hpp"
#include "core/people/leg_evaluation.hpp"
#include "drivers/replay/annotated_scans.hpp"
#include "drivers/replay/rosbag.hpp"
#include "tools/common/cli.hpp"
#include "tools/eval/commands.hpp"

namespace att::eval {

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: attention-eval legs [--json] [--data DIR] [--model FILE] [--params YAML] [--threshold T]\n"
               "                           [--validation-bag NAME] [--negative-bag NAME]\n\n"
               "Precision, recall and average precision of the leg detector on the held-out annotated\n"
               "scans (match within 0.15 m and within 0.3 m), and false detections per scan on a bag\n"
               "without people.\n\n"
               "  --json                 JSON on stdout (default: text)\n"
               "  --data DIR             folder with the bags (default %s)\n"
               "  --model FILE           leg classifier (default %s)\n"
               "  --params YAML          a YAML map of leg detector parameters (keys of people.legs)\n"
               "  --threshold T          vote fraction for a detection (default: the parameter's, 0.3)\n"
               "  --validation-bag NAME  annotated bag in DIR (default positive_7_extracted.bag)\n"
               "  --negative-bag NAME    bag without people in DIR (default negative_2.bag; all LaserScan topics)\n",
               ATT_LEGS_DATA_DIR, ATT_LEGS_MODEL);
}

struct Match {
  core::people::PrPoint at;
  double ap = 0;
  double candidate_recall = 0;  ///< recall if every segment were a detection (upper bound)
};

}  // namespace

int legs(int argc, char** argv) {
  std::string data = ATT_LEGS_DATA_DIR, model = ATT_LEGS_MODEL, params_file;
  std::string val_bag = "positive_7_extracted.bag", neg_bag = "negative_2.bag";
  bool json = false;
  double threshold = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--data") {
      data = val();
    } else if (a == "--model") {
      model = val();
    } else if (a == "--params") {
      params_file = val();
    } else if (a == "--threshold") {
      threshold = std::stod(val());
    } else if (a == "--validation-bag") {
      val_bag = val();
    } else if (a == "--negative-bag") {
      neg_bag = val();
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

  // Held-out annotated scans: score every candidate once, then sweep thresholds.
  const auto frames = drivers::replay::load_annotated_scans(data + "/" + val_bag);
  std::vector<core::people::ScoredFrame> scored(frames.size());
  std::vector<core::people::LegCandidate> cands;
  long annotations = 0;
  double detect_s = 0;
  tools::Progress prog("scoring " + val_bag, frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    core::people::extract_leg_candidates(p, frames[k].scan, cands);
    auto& f = scored[k];
    for (const auto& c : cands) f.candidates_m.push_back(c.centroid_m);
    det.score(cands, f.scores);
    f.annotations_m = frames[k].annotations_m;
    annotations += static_cast<long>(f.annotations_m.size());
    const auto t0 = std::chrono::steady_clock::now();
    (void)det.detect(frames[k].scan);
    detect_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    prog.update(k + 1);
  }
  prog.done();
  std::map<std::string, Match> res;
  for (double d : {0.15, 0.3}) {
    Match m;
    m.at = core::people::evaluate_at(scored, p.confidence_threshold, d);
    m.ap = core::people::precision_recall_curve(scored, d).average_precision;
    m.candidate_recall = core::people::evaluate_at(scored, -1.0, d).recall;
    res[d < 0.2 ? "match_0.15m" : "match_0.3m"] = m;
  }

  // No people at all: every detection is false.
  std::map<std::string, std::pair<long, long>> per_topic;  // topic -> (scans, detections)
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
      bag.read(msgs[k], buf);
      drivers::replay::deserialize(buf.data(), buf.size(), rs);
      drivers::replay::to_hal(rs, s);
      auto& e = per_topic[bag.connection(msgs[k]).topic];
      e.first += 1;
      e.second += static_cast<long>(det.detect(s).size());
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
  const double us_per_scan = frames.empty() ? 0.0 : 1e6 * detect_s / static_cast<double>(frames.size());

  if (json) {
    std::printf("{");
    for (const auto& [k, m] : res)
      std::printf("\"%s\": {\"precision\": %.4f, \"recall\": %.4f, \"ap\": %.4f, \"tp\": %ld, \"fp\": %ld, \"fn\": %ld, "
                  "\"candidate_recall\": %.4f}, ",
                  k.c_str(), m.at.precision, m.at.recall, m.ap, m.at.tp, m.at.fp, m.at.fn, m.candidate_recall);
    std::printf("\"negatives\": {\"false_per_scan\": %.4f, \"scans\": %ld, \"false_detections\": %ld, \"per_topic\": {",
                fps, neg_scans, neg_det);
    bool first = true;
    for (const auto& [t, e] : per_topic) {
      std::printf("%s\"%s\": %.4f", first ? "" : ", ", t.c_str(),
                  e.first ? static_cast<double>(e.second) / static_cast<double>(e.first) : 0.0);
      first = false;
    }
    std::printf("}}, \"validation\": {\"bag\": \"%s\", \"scans\": %zu, \"annotations\": %ld}, \"threshold\": %.3f, "
                "\"model\": \"%s\", \"detect_us_per_scan\": %.1f}\n",
                val_bag.c_str(), frames.size(), annotations, p.confidence_threshold, model.c_str(), us_per_scan);
  } else {
    std::printf("leg detector on %s (%zu scans, %ld annotated legs), threshold %.2f, model %s\n", val_bag.c_str(),
                frames.size(), annotations, p.confidence_threshold, model.c_str());
    for (const auto& [k, m] : res)
      std::printf("  %-12s precision %.3f  recall %.3f  AP %.3f  (tp %ld, fp %ld, fn %ld; segment recall %.3f)\n",
                  k.c_str(), m.at.precision, m.at.recall, m.ap, m.at.tp, m.at.fp, m.at.fn, m.candidate_recall);
    std::printf("negatives %s: %.3f false detections per scan (%ld in %ld scans)\n", neg_bag.c_str(), fps, neg_det,
                neg_scans);
    for (const auto& [t, e] : per_topic)
      std::printf("  %-12s %.3f per scan (%ld scans)\n", t.c_str(),
                  e.first ? static_cast<double>(e.second) / static_cast<double>(e.first) : 0.0, e.first);
    std::printf("detection time %.1f us per scan (768 beams)\n", us_per_scan);
  }
  return 0;
}

}  // namespace att::eval
