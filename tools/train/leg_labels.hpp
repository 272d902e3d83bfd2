#pragma once
// Reading the CSV of `attention-train annotate-legs` (tests/data/laser/labels/NAME.csv)
// together with its recording NAME.bag; used by `attention-train legs --label-bags` and
// `attention-eval legs --label-bag`. Header-only, offline tools only.
#include <Eigen/Core>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "drivers/replay/annotated_scans.hpp"

namespace att::tools {

/// A recording with semi-automatic labels: per scan, the labelled candidate centroids and
/// their labels (1 leg, 2 two legs in one segment, -1 ambiguous); every other candidate
/// is background. Scans outside [first, last] (last < 0: to the end) are not to be used.
struct LabelledBag {
  std::string name;
  long first = 0, last = -1;
  std::vector<hal::LaserScan> scans;
  std::vector<std::vector<std::pair<Eigen::Vector2d, int>>> rows;  // per scan
  bool used(std::size_t k) const { return static_cast<long>(k) >= first && (last < 0 || static_cast<long>(k) <= last); }
};

/// spec = NAME[:FIRST-LAST]; reads DIR/NAME.bag and DIR/labels/NAME.csv. Refuses
/// positive_7's session (held out). Throws with the file and line on malformed input.
inline LabelledBag load_labelled_bag(const std::string& dir, const std::string& spec) {
  LabelledBag lb;
  const auto colon = spec.find(':');
  lb.name = spec.substr(0, colon);
  if (lb.name.find("positive_7") != std::string::npos)
    throw std::runtime_error("'" + lb.name + "' is from positive_7's session (held out); do not train on it");
  if (colon != std::string::npos) {
    const std::string r = spec.substr(colon + 1);
    const auto dash = r.find('-');
    if (dash == std::string::npos) throw std::runtime_error("expected NAME:FIRST-LAST, got '" + spec + "'");
    lb.first = std::stol(r.substr(0, dash));
    lb.last = std::stol(r.substr(dash + 1));
  }
  lb.scans = drivers::replay::load_scans(dir + "/" + lb.name + ".bag");
  lb.rows.resize(lb.scans.size());
  const std::string csv = dir + "/labels/" + lb.name + ".csv";
  std::ifstream f(csv);
  if (!f) throw std::runtime_error("cannot read labels '" + csv + "' (write them with `attention-train annotate-legs`)");
  std::string line;
  long n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line.rfind("scan,", 0) == 0) continue;
    std::size_t k = 0;
    double stamp = 0, x = 0, y = 0;
    int label = 0;
    if (std::sscanf(line.c_str(), "%zu,%lf,%lf,%lf,%d", &k, &stamp, &x, &y, &label) != 5 || k >= lb.scans.size())
      throw std::runtime_error(csv + ":" + std::to_string(n) + ": malformed row or scan index beyond the bag's " +
                               std::to_string(lb.scans.size()) + " scans");
    lb.rows[k].emplace_back(Eigen::Vector2d(x, y), label);
  }
  return lb;
}

}  // namespace att::tools
