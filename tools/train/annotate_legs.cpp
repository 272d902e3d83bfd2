// attention-train annotate-legs: semi-automatic person labels for a recording from a
// stationary scanner (core/people/leg_autolabel.hpp has the rule). Writes a CSV of the
// candidate segments it labels as a person's leg (1), both legs in one segment (2) or
// ambiguous (-1); every other candidate segment of the recording is background (0).
// `attention-train legs --labels FILE` trains on it. Refuses recordings of positive_7's
// session (the held-out bag).
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <utility>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/bind/people.hpp"
#include "core/people/leg_autolabel.hpp"
#include "drivers/replay/annotated_scans.hpp"
#include "tools/common/cli.hpp"
#include "tools/train/commands.hpp"

namespace att::train {

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: attention-train annotate-legs --bag FILE [--topic T] [--out FILE] [--params YAML]\n"
               "                                     [--min-travel M] [--min-scans N] [--first-scan K] [--last-scan K]\n\n"
               "Proposes person labels for the scans of a stationary scanner: foreground segments (nearer\n"
               "than the per-beam background) grouped into blobs, tracked, and kept as a person if the track\n"
               "lives >= min-scans scans and spans >= min-travel m (core/people/leg_autolabel.hpp). Writes one CSV\n"
               "row per labelled candidate segment (label 1 leg, 2 two legs in one segment, -1 ambiguous);\n"
               "candidates not in the file are background. Prints a JSON summary on stdout.\n\n"
               "  --bag FILE       ROS 1 bag with sensor_msgs/LaserScan (refused: positive_7's session)\n"
               "  --topic T        scan topic (default: all LaserScan topics; must be one scanner)\n"
               "  --out FILE       CSV to write (default: stdout summary only)\n"
               "  --params YAML    leg detector parameters (keys of people.legs; segmentation as the detector's)\n"
               "  --min-travel M   a track is a person if its positions span at least M (default 1.0)\n"
               "  --min-scans N    ... and it lives at least N scans (default 8)\n"
               "  --motion-window S  label a person track's blob only if the track moved 0.3 m within S\n"
               "                   seconds of it (default 2; a large value labels standing phases too)\n"
               "  --first-scan K / --last-scan K  write only rows of scans K.. / ..K (the background uses all)\n"
               "  --gt-out FILE    also write person ground truth for `attention-eval track-bag --gt`:\n"
               "                   stamp_s,id,x_m,y_m = mean of each person blob's labelled segments per scan\n");
}

}  // namespace

int annotate_legs(int argc, char** argv) {
  std::string bag, topic, out, params_file, gt_out;
  core::people::AutoLabelParams ap;
  long first = 0, last = -1;
  for (tools::ArgCursor args(argc, argv); args.next();) {
    const std::string& a = args.option();
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--bag") {
      bag = args.value();
    } else if (a == "--topic") {
      topic = args.value();
    } else if (a == "--out") {
      out = args.value();
    } else if (a == "--params") {
      params_file = args.value();
    } else if (a == "--min-travel") {
      ap.min_travel_m = args.real();
    } else if (a == "--motion-window") {
      ap.motion_window_s = args.real();
    } else if (a == "--min-scans") {
      ap.min_scans = args.integer();
    } else if (a == "--gt-out") {
      gt_out = args.value();
    } else if (a == "--first-scan") {
      first = args.whole();
    } else if (a == "--last-scan") {
      last = args.whole();
    } else {
      std::fprintf(stderr, "attention-train annotate-legs: error: unknown option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  if (bag.empty()) throw std::runtime_error("--bag is required (try --help)");
  if (bag.find("positive_7") != std::string::npos)
    throw std::runtime_error("'" + bag + "' is a recording of positive_7's session, the held-out set; not annotated");
  core::people::LegDetectorParams p;
  if (!params_file.empty()) {
    config::Reader r(config::load_yaml_file(params_file), params_file);
    config::read(r, p);
    r.finish();
  }
  const auto scans = drivers::replay::load_scans(bag, topic.empty() ? std::vector<std::string>{} : std::vector{topic});
  if (scans.empty()) throw std::runtime_error("no LaserScan messages in '" + bag + "'");
  std::fprintf(stderr, "attention-train annotate-legs: %zu scans, labelling...\n", scans.size());
  const auto labels = core::people::auto_label_people(scans, p, ap);
  std::map<int, long> count;
  std::map<int, int> persons;  // track -> 1
  long rows = 0;
  std::ofstream f;
  if (!out.empty()) {
    f.open(out);
    if (!f) throw std::runtime_error("cannot write '" + out + "'");
    f << "# Person labels proposed by `attention-train annotate-legs` (rule: core/people/leg_autolabel.hpp)\n"
         "# for the scans of " << bag.substr(bag.find_last_of('/') + 1) << (topic.empty() ? "" : " topic " + topic)
      << ", min_travel " << ap.min_travel_m << " m, min_scans " << ap.min_scans << ".\n"
         "# The recording is Angus Leigh's leg_tracker data (BSD-3-Clause, see LICENSE beside this file);\n"
         "# these labels are derived from it under the same licence.\n"
         "# label: 1 leg, 2 both legs in one segment, -1 ambiguous (left out); candidates not listed are background.\n"
         "scan,stamp_s,x_m,y_m,label,points,width_m,track\n";
  }
  for (const auto& l : labels) {
    if (static_cast<long>(l.scan) < first || (last >= 0 && static_cast<long>(l.scan) > last)) continue;
    ++count[l.label];
    if (l.label > 0) persons[l.track] = 1;
    if (l.label == 0 || !f.is_open()) continue;
    char line[200];
    std::snprintf(line, sizeof line, "%zu,%.6f,%.4f,%.4f,%d,%d,%.4f,%d\n", l.scan,
                  std::chrono::duration<double>(scans[l.scan].header.stamp.time_since_epoch()).count(), l.position_m.x(), l.position_m.y(),
                  l.label, l.points, l.width_m, l.track);
    f << line;
    ++rows;
  }
  long gt_rows = 0;
  if (!gt_out.empty()) {
    std::ofstream g(gt_out);
    if (!g) throw std::runtime_error("cannot write '" + gt_out + "'");
    g << "stamp_s,id,x_m,y_m\n";
    std::map<std::pair<std::size_t, int>, std::pair<Eigen::Vector2d, int>> blob;  // (scan, track) -> sum, n
    for (const auto& l : labels) {
      if (l.label <= 0 || static_cast<long>(l.scan) < first || (last >= 0 && static_cast<long>(l.scan) > last)) continue;
      auto& e = blob.try_emplace({l.scan, l.track}, Eigen::Vector2d::Zero(), 0).first->second;
      e.first += l.position_m;
      ++e.second;
    }
    for (const auto& [key, e] : blob) {
      const Eigen::Vector2d c = e.first / e.second;
      char line[160];
      std::snprintf(line, sizeof line, "%.6f,%d,%.4f,%.4f\n",
                    std::chrono::duration<double>(scans[key.first].header.stamp.time_since_epoch()).count(), key.second,
                    c.x(), c.y());
      g << line;
      ++gt_rows;
    }
  }
  std::printf("{\"bag\": \"%s\", \"scans\": %zu, \"legs\": %ld, \"two_legs\": %ld, \"ambiguous\": %ld, "
              "\"background\": %ld, \"person_tracks\": %zu, \"rows\": %ld, \"gt_rows\": %ld}\n",
              bag.c_str(), scans.size(), count[1], count[2], count[-1], count[0], persons.size(), rows, gt_rows);
  return 0;
}

}  // namespace att::train
