// make-object-textures: draws the procedural "product packaging" textures of the
// simulated household objects (config/objects/<name>.png) and the object list
// (config/objects/objects.yaml). Everything is drawn with OpenCV primitives from a fixed
// seed, so the output is reproducible and licence-clean (CC0, see config/objects/LICENSE).
//
//   make-object-textures [--out DIR] [--seed N]
//
// Some objects are deliberately of similar colour (cornflakes / muesli / crackers /
// detergent are all orange-yellow, cola / lemonade / ketchup are red) so that colour
// histograms alone cannot tell them apart. Objects with in_database: false are meant to be
// left out of the recognition database (the "unknown object" trials).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

namespace {

enum class Pattern { kStripes, kChecker, kDots, kWaves, kDiagonal, kRings, kPlain };

struct Design {
  std::string name;
  std::string brand;       // big text
  bool cylinder;
  double sx, sy, sz;       // size in m (box: front width, depth, height; cylinder: diameter, diameter, height)
  cv::Scalar base, accent, text;  // BGR
  Pattern pattern;
  bool in_database;
};

// BGR helpers
cv::Scalar bgr(int r, int g, int b) { return cv::Scalar(b, g, r); }

const std::vector<Design>& designs() {
  static const std::vector<Design> d = {
      {"cornflakes", "FLAKES", false, 0.19, 0.07, 0.28, bgr(240, 180, 20), bgr(220, 40, 30), bgr(200, 20, 20), Pattern::kRings, true},
      {"muesli", "MUESLI", false, 0.18, 0.07, 0.26, bgr(235, 170, 30), bgr(120, 70, 20), bgr(90, 40, 10), Pattern::kStripes, true},
      {"crackers", "CRACK", false, 0.20, 0.06, 0.15, bgr(230, 150, 40), bgr(200, 50, 20), bgr(250, 240, 220), Pattern::kDots, true},
      {"milk", "MILK", false, 0.075, 0.075, 0.20, bgr(245, 245, 245), bgr(30, 80, 200), bgr(20, 40, 160), Pattern::kDots, true},
      {"orange_juice", "JUICE", false, 0.075, 0.075, 0.20, bgr(250, 140, 10), bgr(40, 160, 40), bgr(255, 255, 255), Pattern::kWaves, true},
      {"green_tea", "TEA", false, 0.13, 0.07, 0.09, bgr(40, 150, 60), bgr(230, 240, 200), bgr(255, 255, 255), Pattern::kDiagonal, true},
      {"coffee", "COFFEE", false, 0.10, 0.10, 0.16, bgr(70, 40, 20), bgr(210, 170, 60), bgr(230, 200, 90), Pattern::kChecker, true},
      {"cola", "COLA", true, 0.066, 0.066, 0.12, bgr(200, 20, 25), bgr(250, 250, 250), bgr(255, 255, 255), Pattern::kWaves, true},
      {"lemonade", "LEMON", true, 0.066, 0.066, 0.12, bgr(210, 30, 40), bgr(250, 230, 40), bgr(250, 230, 40), Pattern::kDiagonal, true},
      {"chips", "CHIPS", true, 0.075, 0.075, 0.23, bgr(30, 120, 40), bgr(250, 210, 40), bgr(250, 220, 60), Pattern::kStripes, true},
      {"cookies", "COOKIE", false, 0.15, 0.05, 0.20, bgr(30, 70, 170), bgr(140, 90, 40), bgr(255, 255, 255), Pattern::kDots, true},
      {"rice", "RICE", false, 0.12, 0.06, 0.18, bgr(250, 250, 240), bgr(200, 30, 40), bgr(200, 20, 30), Pattern::kChecker, true},
      {"pasta", "PASTA", false, 0.10, 0.06, 0.25, bgr(20, 60, 160), bgr(250, 220, 30), bgr(250, 220, 30), Pattern::kStripes, true},
      {"soap", "SOAP", false, 0.10, 0.05, 0.07, bgr(200, 100, 200), bgr(255, 255, 255), bgr(90, 20, 110), Pattern::kRings, true},
      {"toothpaste", "DENT", false, 0.19, 0.05, 0.05, bgr(240, 240, 250), bgr(20, 150, 200), bgr(200, 30, 40), Pattern::kWaves, true},
      // Not in the recognition database: these must come out "unknown".
      {"detergent", "WASH", false, 0.16, 0.08, 0.24, bgr(245, 160, 30), bgr(30, 90, 200), bgr(255, 255, 255), Pattern::kDiagonal, false},
      {"ketchup", "TOMATO", true, 0.07, 0.07, 0.19, bgr(190, 25, 30), bgr(40, 130, 40), bgr(255, 255, 255), Pattern::kRings, false},
      {"sponge", "SPONGE", false, 0.11, 0.07, 0.05, bgr(240, 230, 60), bgr(40, 170, 70), bgr(30, 90, 30), Pattern::kChecker, false},
  };
  return d;
}

const char* kWords[] = {"NATURAL", "FRESH", "ORIGINAL", "CLASSIC", "NEW", "BIO", "500g", "1L", "EXTRA",
                        "FAMILY", "PREMIUM", "light", "crispy", "since 1921", "BEST", "quality", "mild", "fine"};

cv::Scalar mix(const cv::Scalar& a, const cv::Scalar& b, double t) { return a * (1.0 - t) + b * t; }

double luma(const cv::Scalar& c) { return 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2]; }

// The candidate colour with the largest luminance contrast against the background.
cv::Scalar contrasting(const cv::Scalar& bg, const std::vector<cv::Scalar>& candidates) {
  cv::Scalar best = candidates.front();
  for (const auto& c : candidates)
    if (std::abs(luma(c) - luma(bg)) > std::abs(luma(best) - luma(bg))) best = c;
  return best;
}

void draw_pattern(cv::Mat& img, const Design& d, std::mt19937& rng) {
  const int w = img.cols, h = img.rows;
  std::uniform_real_distribution<double> U(0, 1);
  const cv::Scalar soft = mix(d.base, d.accent, 0.55);
  switch (d.pattern) {
    case Pattern::kStripes:
      for (int y = 0; y < h; y += 48) cv::rectangle(img, {0, y}, {w, y + 14}, soft, cv::FILLED);
      break;
    case Pattern::kChecker:
      for (int y = 0; y < h; y += 40)
        for (int x = 0; x < w; x += 40)
          if (((x + y) / 40) % 2 == 0) cv::rectangle(img, {x, y}, {x + 39, y + 39}, soft, cv::FILLED);
      break;
    case Pattern::kDots:
      for (int i = 0; i < 40; ++i)
        cv::circle(img, {int(U(rng) * w), int(U(rng) * h)}, 6 + int(U(rng) * 14), soft, cv::FILLED, cv::LINE_AA);
      break;
    case Pattern::kWaves:
      for (int k = 0; k < 5; ++k) {
        std::vector<cv::Point> pts;
        for (int x = 0; x <= w; x += 8)
          pts.emplace_back(x, int(h * (0.15 + 0.18 * k) + 18 * std::sin(x * 0.03 + k)));
        cv::polylines(img, pts, false, soft, 10, cv::LINE_AA);
      }
      break;
    case Pattern::kDiagonal:
      for (int x = -h; x < w; x += 50) cv::line(img, {x, h}, {x + h, 0}, soft, 12, cv::LINE_AA);
      break;
    case Pattern::kRings:
      for (int r = 30; r < std::max(w, h); r += 45)
        cv::circle(img, {w / 2, h / 3}, r, soft, 9, cv::LINE_AA);
      break;
    case Pattern::kPlain:
      break;
  }
}

void draw_logo(cv::Mat& img, const Design& d, cv::Point c, int r, std::mt19937& rng) {
  std::uniform_int_distribution<int> kind(0, 2);
  cv::circle(img, c, r, d.accent, cv::FILLED, cv::LINE_AA);
  cv::circle(img, c, r, d.text, 4, cv::LINE_AA);
  switch (kind(rng)) {
    case 0: {  // star
      std::vector<cv::Point> pts;
      for (int i = 0; i < 10; ++i) {
        const double a = i * CV_PI / 5 - CV_PI / 2, rr = (i % 2 ? 0.4 : 0.85) * r;
        pts.emplace_back(c.x + int(rr * std::cos(a)), c.y + int(rr * std::sin(a)));
      }
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{pts}, d.base, cv::LINE_AA);
      break;
    }
    case 1:  // triangle + bar
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{{{c.x - r / 2, c.y + r / 2}, {c.x + r / 2, c.y + r / 2}, {c.x, c.y - r / 2}}},
                   d.base, cv::LINE_AA);
      cv::rectangle(img, {c.x - r / 2, c.y + r / 2 + 4}, {c.x + r / 2, c.y + r / 2 + 12}, d.text, cv::FILLED);
      break;
    default:  // letter
      cv::putText(img, d.brand.substr(0, 1), {c.x - r / 2, c.y + r / 2}, cv::FONT_HERSHEY_TRIPLEX, r / 22.0, d.base,
                  5, cv::LINE_AA);
  }
}

cv::Mat draw(const Design& d, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  // Texture aspect follows the face it is mapped onto: box front face (x by z),
  // cylinder: circumference by height. ~1400 px per metre.
  const double ppm = 1400.0;
  const double wm = d.cylinder ? CV_PI * d.sx : d.sx;
  const int w = std::max(160, int(wm * ppm)), h = std::max(160, int(d.sz * ppm));
  cv::Mat img(h, w, CV_8UC3);
  // vertical gradient base
  for (int y = 0; y < h; ++y)
    img.row(y).setTo(mix(d.base, d.base * 0.8, double(y) / h));
  draw_pattern(img, d, rng);
  // brand banner
  const int band_y = int(h * (0.30 + 0.2 * U(rng)));
  const int band_h = std::max(40, h / 6);
  cv::rectangle(img, {0, band_y}, {w, band_y + band_h}, d.accent, cv::FILLED);
  cv::rectangle(img, {0, band_y}, {w, band_y + band_h}, d.text, 3);
  int base_line = 0;
  double scale = 3.0;
  for (; scale > 0.5; scale *= 0.92) {
    cv::Size ts = cv::getTextSize(d.brand, cv::FONT_HERSHEY_DUPLEX, scale, 4, &base_line);
    if (ts.width < w * 0.86 && ts.height < band_h * 0.75) break;
  }
  cv::Size ts = cv::getTextSize(d.brand, cv::FONT_HERSHEY_DUPLEX, scale, 4, &base_line);
  const cv::Scalar brand_colour =
      std::abs(luma(d.text) - luma(d.accent)) > 70 ? d.text
                                                    : contrasting(d.accent, {d.text, d.base, cv::Scalar(20, 20, 20),
                                                                             cv::Scalar(250, 250, 250)});
  cv::putText(img, d.brand, {(w - ts.width) / 2, band_y + (band_h + ts.height) / 2}, cv::FONT_HERSHEY_DUPLEX, scale,
              brand_colour, 4, cv::LINE_AA);
  // logo(s)
  const int r = std::max(20, std::min(w, h) / 7);
  draw_logo(img, d, {int(w * (0.25 + 0.5 * U(rng))), std::max(r + 6, band_y - r - 10)}, r, rng);
  if (d.cylinder) draw_logo(img, d, {int(w * 0.8), h - r - 12}, r * 3 / 4, rng);
  // small text lines
  const int y0 = band_y + band_h + 30;
  for (int y = y0, i = 0; y < h - 50 && i < 4; y += 34, ++i) {
    const char* word = kWords[rng() % (sizeof(kWords) / sizeof(kWords[0]))];
    const cv::Scalar c = std::abs(luma(d.text) - luma(d.base)) > 70
                             ? d.text
                             : contrasting(d.base, {d.text, cv::Scalar(20, 20, 20), cv::Scalar(250, 250, 250)});
    cv::putText(img, word, {10 + int(U(rng) * w * 0.3), y}, cv::FONT_HERSHEY_SIMPLEX, 0.9, c, 2, cv::LINE_AA);
  }
  // barcode bottom right
  const int bx = w - std::min(110, w / 2) - 8, by = h - 46;
  cv::rectangle(img, {bx - 4, by - 4}, {w - 4, h - 4}, cv::Scalar(255, 255, 255), cv::FILLED);
  for (int x = bx; x < w - 8;) {
    const int bw = 1 + int(rng() % 4);
    if (rng() % 2) cv::rectangle(img, {x, by}, {x + bw - 1, h - 10}, cv::Scalar(0, 0, 0), cv::FILLED);
    x += bw + 1;
  }
  // border
  cv::rectangle(img, {0, 0}, {w - 1, h - 1}, d.text, 3);
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "config/objects";
  std::uint32_t seed = 20100613;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: make-object-textures [--out DIR] [--seed N]\n"
          "Draws procedural product-packaging textures DIR/<name>.png and DIR/objects.yaml.\n");
      return 0;
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--seed" && i + 1 < argc) {
      seed = static_cast<std::uint32_t>(std::strtoul(argv[++i], nullptr, 10));
    } else {
      std::fprintf(stderr, "make-object-textures: error: unknown argument '%s'\n", a.c_str());
      return 1;
    }
  }
  std::filesystem::create_directories(out);
  std::ofstream yaml(out + "/objects.yaml");
  yaml << "# Simulated household objects (generated by tools/make-object-textures; CC0).\n"
          "# size_m as sim::ObjectSpec: box x (depth, towards the viewer when held) y (width) z (height);\n"
          "# cylinder diameter diameter height. The texture (<name>.png beside this file) shows the\n"
          "# box's front face (width x height) or the cylinder's full circumference.\n"
          "# in_database: false = left out of the recognition database (unknown-object trials).\n"
          "objects:\n";
  std::uint32_t k = 0;
  for (const Design& d : designs()) {
    const cv::Mat img = draw(d, seed + 7919 * (k++));
    const std::string file = out + "/" + d.name + ".png";
    if (!cv::imwrite(file, img)) {
      std::fprintf(stderr, "make-object-textures: error: cannot write %s\n", file.c_str());
      return 1;
    }
    char line[512];
    std::snprintf(line, sizeof line,
                  "  - {name: %s, shape: %s, size_m: [%.3f, %.3f, %.3f], texture: %s.png, in_database: %s}\n",
                  d.name.c_str(), d.cylinder ? "cylinder" : "box", d.cylinder ? d.sx : d.sy, d.cylinder ? d.sy : d.sx, d.sz, d.name.c_str(),
                  d.in_database ? "true" : "false");
    yaml << line;
    std::fprintf(stderr, "%s %dx%d\n", file.c_str(), img.cols, img.rows);
  }
  return 0;
}
