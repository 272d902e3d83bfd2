// attention-sim SCENARIO --out DIR [--seconds N] [--seed N] [--image-rate HZ] [--no-images]
// Renders a scenario in lockstep and writes, into DIR:
//   laser/NNNNNN.png        top view of both scans (base frame, x up, 1 px = 1 cm;
//                           low laser cyan, high laser magenta, true people as circles)
//   tof_depth/NNNNNN.png    16-bit depth in millimetres (0 = invalid)
//   tof_amplitude/NNNNNN.png 8-bit amplitude (each frame scaled by its 99th percentile)
//   colour/NNNNNN.png       colour camera
//   ground_truth.jsonl      one GroundTruth JSON line per low-laser scan (40 Hz)
// The head follows the nearest person's head, so that the images show faces.
// Progress on stderr; a one-line JSON summary on stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "drivers/sim/lockstep.hpp"
#include "drivers/sim/world.hpp"
#include "tools/common/cli.hpp"

namespace {

using namespace att;

const char* kUsage =
    "usage: attention-sim SCENARIO --out DIR [--seconds N] [--seed N] [--image-rate HZ] [--no-images]\n"
    "\n"
    "Renders a simulator scenario (config/scenarios/*.yaml) to files for inspection:\n"
    "laser top views, ToF depth (16-bit mm) and amplitude, colour frames (PNG) and\n"
    "ground truth as JSON lines (DIR/ground_truth.jsonl, one line per low-laser scan).\n"
    "\n"
    "  --out DIR         output directory (created)\n"
    "  --seconds N       simulated duration (default: the scenario's duration_s)\n"
    "  --seed N          override the scenario's seed\n"
    "  --image-rate HZ   PNG output rate per sensor (default 5; sensors run at full rate)\n"
    "  --no-images       ground truth only\n";

std::string frame_name(std::uint64_t n) {
  char b[32];
  std::snprintf(b, sizeof b, "%06llu.png", static_cast<unsigned long long>(n));
  return b;
}

class Writer : public sim::LockstepVisitor {
 public:
  Writer(const sim::World& w, sim::Lockstep& ls, std::filesystem::path out, double image_rate, bool images,
         double seconds)
      : w_(w), ls_(ls), out_(std::move(out)), period_(image_rate > 0 ? 1.0 / image_rate : 1e18), images_(images),
        progress_("attention-sim", static_cast<std::size_t>(std::ceil(seconds * 10))) {
    truth_.open(out_ / "ground_truth.jsonl");
    if (!truth_) throw std::runtime_error("cannot write " + (out_ / "ground_truth.jsonl").string());
    if (images_) {
      for (const char* d : {"laser", "tof_depth", "tof_amplitude", "colour"}) std::filesystem::create_directories(out_ / d);
    }
  }

  void on_laser(int which, const hal::LaserScan& s) override {
    const double t = w_.sim_seconds(s.header.stamp);
    if (which == 1) {
      high_ = s;
      return;
    }
    const sim::GroundTruth g = w_.ground_truth(s.header.stamp);
    truth_ << g.to_json() << '\n';
    ++truth_lines_;
    progress_.update(static_cast<std::size_t>(t * 10));
    if (images_ && due(t, next_laser_)) write_top_view(s, g);
  }

  void on_tof(const hal::TofFrame& f) override {
    look_at_nearest(f.header.stamp);
    const double t = w_.sim_seconds(f.header.stamp);
    if (!images_ || !due(t, next_tof_)) return;
    const int W = f.intrinsics.width, H = f.intrinsics.height;
    cv::Mat depth(H, W, CV_16UC1), amp(H, W, CV_8UC1);
    // Amplitude falls with 1/r^2: scale each PNG by its 99th percentile for viewing.
    std::vector<float> sorted(f.amplitude.begin(), f.amplitude.end());
    float scale = f.amplitude_max;
    if (!sorted.empty()) {
      auto q = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() * 99 / 100);
      std::nth_element(sorted.begin(), q, sorted.end());
      if (*q > 0) scale = *q;
    }
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        const float d = f.depth_m[i];
        depth.at<std::uint16_t>(v, u) = d > 0 && d == d ? static_cast<std::uint16_t>(std::min(65535.f, d * 1000.f)) : 0;
        const float a = scale > 0 ? f.amplitude[i] / scale : 0.f;
        amp.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::clamp(a * 255.f, 0.f, 255.f));
      }
    }
    write(out_ / "tof_depth" / frame_name(tof_n_), depth);
    write(out_ / "tof_amplitude" / frame_name(tof_n_), amp);
    ++tof_n_;
  }

  void on_colour(const hal::ColourImage& c) override {
    const double t = w_.sim_seconds(c.header.stamp);
    if (!images_ || !due(t, next_colour_)) return;
    cv::Mat m(c.intrinsics.height, c.intrinsics.width, CV_8UC3, const_cast<std::uint8_t*>(c.bgr.data()));
    write(out_ / "colour" / frame_name(colour_n_++), m);
  }

  void finish() {
    progress_.done();
    std::printf("{\"out\": \"%s\", \"ground_truth_lines\": %llu, \"laser_png\": %llu, \"tof_png\": %llu, "
                "\"colour_png\": %llu}\n",
                out_.string().c_str(), static_cast<unsigned long long>(truth_lines_),
                static_cast<unsigned long long>(laser_n_), static_cast<unsigned long long>(tof_n_),
                static_cast<unsigned long long>(colour_n_));
  }

 private:
  bool due(double t, double& next) {
    if (t + 1e-9 < next) return false;
    next = t + period_;
    return true;
  }
  static void write(const std::filesystem::path& p, const cv::Mat& m) {
    if (!cv::imwrite(p.string(), m)) throw std::runtime_error("cannot write " + p.string());
  }

  void write_top_view(const hal::LaserScan& low, const sim::GroundTruth& g) {
    constexpr int kSize = 1000;  // 10 m x 10 m, robot at the centre-bottom third
    constexpr double kPxPerM = 100.0;
    cv::Mat img(kSize, kSize, CV_8UC3, cv::Scalar(25, 25, 25));
    auto to_px = [&](double x, double y) {  // base frame -> image (x up, y left)
      return cv::Point(static_cast<int>(kSize / 2 - y * kPxPerM), static_cast<int>(kSize * 0.7 - x * kPxPerM));
    };
    for (int m = -5; m <= 5; ++m) {
      cv::line(img, to_px(m, -10), to_px(m, 10), cv::Scalar(45, 45, 45), 1);
      cv::line(img, to_px(-10, m), to_px(10, m), cv::Scalar(45, 45, 45), 1);
    }
    auto draw = [&](const hal::LaserScan& s, const hal::Mount& mount, cv::Scalar colour) {
      const Eigen::Isometry3d T = mount.transform();
      for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
        if (!s.valid(i)) continue;
        const Eigen::Vector3d p = T * Eigen::Vector3d(s.ranges_m[i] * std::cos(s.angle(i)),
                                                      s.ranges_m[i] * std::sin(s.angle(i)), 0);
        const cv::Point q = to_px(p.x(), p.y());
        if (q.x >= 0 && q.y >= 0 && q.x < kSize && q.y < kSize) cv::circle(img, q, 1, colour, cv::FILLED);
      }
    };
    const Eigen::Isometry3d base_T_world = g.world_to_base.inverse();
    for (const auto& p : g.persons) {
      if (!p.present) continue;
      const Eigen::Vector3d b = base_T_world * p.position_m;
      cv::circle(img, to_px(b.x(), b.y()), 25, cv::Scalar(0, 200, 255), 1, cv::LINE_AA);
      cv::putText(img, p.name + (p.phase != sim::GesturePhase::kNone ? std::string(" ") + sim::to_string(p.phase) : ""),
                  to_px(b.x(), b.y()) + cv::Point(28, 0), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 200, 255));
    }
    draw(high_, w_.geometry().laser_high, cv::Scalar(255, 0, 255));
    draw(low, w_.geometry().laser_low, cv::Scalar(255, 255, 0));
    cv::drawMarker(img, to_px(0, 0), cv::Scalar(255, 255, 255), cv::MARKER_TRIANGLE_UP, 16, 2);
    char label[64];
    std::snprintf(label, sizeof label, "t = %.2f s", w_.sim_seconds(low.header.stamp));
    cv::putText(img, label, {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(220, 220, 220));
    write(out_ / "laser" / frame_name(laser_n_++), img);
  }

  void look_at_nearest(hal::Time t) {
    const sim::GroundTruth g = w_.ground_truth(t);
    const Eigen::Isometry3d base_T_world = g.world_to_base.inverse();
    double best = 1e9;
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    for (const auto& p : g.persons) {
      if (!p.present) continue;
      const Eigen::Vector3d h = base_T_world * p.head_m;
      if (h.head<2>().norm() < best && h.x() > 0) {
        best = h.head<2>().norm();
        target = h;
      }
    }
    if (best > 1e8) return;
    const Eigen::Vector3d neck = w_.geometry().base_to_head({0, 0, 0}).translation();
    hal::JointCommand c;
    c.target_rad = {0.0, std::atan2(target.y() - neck.y(), target.x() - neck.x()),
                    -std::atan2(target.z() - neck.z(), (target - neck).head<2>().norm())};
    ls_.head().command(c);
  }

  const sim::World& w_;
  sim::Lockstep& ls_;
  std::filesystem::path out_;
  double period_;
  bool images_;
  att::tools::Progress progress_;
  std::ofstream truth_;
  hal::LaserScan high_;
  double next_laser_ = 0, next_tof_ = 0, next_colour_ = 0;
  std::uint64_t laser_n_ = 0, tof_n_ = 0, colour_n_ = 0, truth_lines_ = 0;
};

double parse_double(const char* opt, const char* v) {
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (!end || *end || !std::isfinite(x)) throw std::runtime_error(std::string(opt) + ": expected a number, got '" + v + "'");
  return x;
}

int run(int argc, char** argv) {
  std::string scenario, out;
  double seconds = -1, image_rate = 5;
  long long seed = -1;
  bool images = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--out") {
      out = value();
    } else if (a == "--seconds") {
      seconds = parse_double("--seconds", value());
      if (seconds <= 0) throw std::runtime_error("--seconds must be positive");
    } else if (a == "--seed") {
      seed = static_cast<long long>(parse_double("--seed", value()));
      if (seed < 0) throw std::runtime_error("--seed must be >= 0");
    } else if (a == "--image-rate") {
      image_rate = parse_double("--image-rate", value());
    } else if (a == "--no-images") {
      images = false;
    } else if (!a.empty() && a[0] == '-') {
      throw std::runtime_error("unknown option " + a + " (try --help)");
    } else if (scenario.empty()) {
      scenario = a;
    } else {
      throw std::runtime_error("more than one scenario given");
    }
  }
  if (scenario.empty() || out.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  sim::Scenario sc = sim::load_scenario(scenario);
  if (seed >= 0) sc.seed = static_cast<std::uint64_t>(seed);
  if (seconds < 0) seconds = sc.duration_s;
  std::filesystem::create_directories(out);
  const sim::World world(std::move(sc), hal::RobotGeometry{}, sim::SensorProfiles{});
  sim::LockstepOptions opt;
  opt.duration_s = seconds;
  opt.colour = images;
  opt.tof = true;  // the head follows people on ToF events
  opt.odometry = false;
  sim::Lockstep ls(world, opt);
  Writer w(world, ls, out, image_rate, images, seconds);
  ls.run(w);
  w.finish();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "attention-sim: error: %s\n", e.what());
    return 1;
  }
}
