#include "drivers/sim/textures.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace att::sim {
namespace {

Texture from_mat(const cv::Mat& m) {
  cv::Mat bgr;
  if (m.channels() == 1) {
    cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = m;
  }
  if (!bgr.isContinuous()) bgr = bgr.clone();
  Texture t;
  t.width = bgr.cols;
  t.height = bgr.rows;
  t.bgr.assign(bgr.data, bgr.data + static_cast<std::size_t>(bgr.cols) * bgr.rows * 3);
  return t;
}


}  // namespace

std::string sim_asset_dir() {
  if (const char* e = std::getenv("ATT_SIM_ASSETS"); e && *e) return e;
  namespace fs = std::filesystem;
  if (fs::exists(fs::path(ATT_SIM_ASSET_DIR) / "faces" / "faces.yaml")) return ATT_SIM_ASSET_DIR;
  return ATT_SIM_INSTALLED_ASSET_DIR;
}

Texture load_texture(const std::string& path, int max_px) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw std::runtime_error(path + ": cannot read image");
  const int big = std::max(m.cols, m.rows);
  if (big > max_px) {
    const double s = static_cast<double>(max_px) / big;
    cv::resize(m, m, cv::Size(), s, s, cv::INTER_AREA);
  }
  return from_mat(m);
}

Texture label_texture(const std::string& text, Bgr colour, int width_px, int height_px) {
  cv::Mat m(height_px, width_px, CV_8UC3, cv::Scalar(colour.b, colour.g, colour.r));
  const int lum = (colour.r * 3 + colour.g * 6 + colour.b) / 10;
  const cv::Scalar ink = lum > 110 ? cv::Scalar(20, 20, 20) : cv::Scalar(240, 240, 240);
  cv::rectangle(m, cv::Rect(4, 4, width_px - 8, height_px - 8), ink, 3);
  // Stripes make the object's texture distinctive for descriptors, the name for humans.
  for (int y = height_px / 6; y < height_px; y += height_px / 4) {
    cv::line(m, {10, y}, {width_px - 10, y + height_px / 10}, ink, 2);
  }
  int base = 0;
  const double scale = 0.5;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::putText(m, text, {std::max(2, (width_px - ts.width) / 2), height_px / 2 + ts.height / 2},
              cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_AA);
  return from_mat(m);
}

Texture tinted(const Texture& t, double gain, Bgr tint_add) {
  Texture o = t;
  for (std::size_t i = 0; i < o.bgr.size(); i += 3) {
    const int add[3] = {tint_add.b, tint_add.g, tint_add.r};
    for (int c = 0; c < 3; ++c) {
      o.bgr[i + c] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(o.bgr[i + c] * gain) + add[c] - 8, 0, 255));
    }
  }
  return o;
}

const std::vector<FaceAsset>& face_assets() {
  static std::once_flag once;
  static std::vector<FaceAsset> faces;
  static std::string error;
  std::call_once(once, [] {
    try {
      const std::string dir = sim_asset_dir() + "/faces";
      const YAML::Node root = YAML::LoadFile(dir + "/faces.yaml");
      for (const auto& f : root["faces"]) {
        FaceAsset a;
        a.name = f["name"].as<std::string>();
        a.frontal = f["view"].as<std::string>() == "frontal";
        const cv::Mat img = cv::imread(dir + "/" + f["file"].as<std::string>(), cv::IMREAD_COLOR);
        if (img.empty()) throw std::runtime_error(dir + "/" + f["file"].as<std::string>() + ": cannot read");
        const auto box = f["face_px"].as<std::vector<int>>();
        const double bx = box.at(0), by = box.at(1), bw = box.at(2), bh = box.at(3);
        cv::Rect crop;
        int out_w = 120, out_h = 160;
        if (a.frontal) {
          // Haar boxes span brows to mouth; widen a little and extend up and down so the
          // crop holds the whole face at the aspect of face_width_m x face_height_m.
          a.face_width_m = 0.155;
          a.face_height_m = 0.205;
          const double w = 1.1 * bw, h = w * a.face_height_m / a.face_width_m;
          crop = cv::Rect(static_cast<int>(bx + bw / 2 - w / 2), static_cast<int>(by + 0.45 * bh - h / 2),
                          static_cast<int>(w), static_cast<int>(h));
        } else {
          // Profile: the whole side of the head (ear to nose), mapped onto the side.
          a.face_width_m = 0.19;
          a.face_height_m = 0.21;
          const double w = 1.0 * bw, h = w * a.face_height_m / a.face_width_m;
          crop = cv::Rect(static_cast<int>(bx), static_cast<int>(by + 0.5 * bh - h / 2), static_cast<int>(w),
                          static_cast<int>(h));
          out_w = 128;
          out_h = static_cast<int>(128 * a.face_height_m / a.face_width_m);
          if (f["looks"] && f["looks"].as<std::string>() == "left") {
            cv::Mat flipped;
            cv::flip(img(crop & cv::Rect(0, 0, img.cols, img.rows)), flipped, 1);
            cv::resize(flipped, flipped, cv::Size(out_w, out_h), 0, 0, cv::INTER_AREA);
            a.texture = from_mat(flipped);  // normalised: texture always looks right
            cv::flip(flipped, flipped, 1);
            a.mirrored = from_mat(flipped);
            faces.push_back(std::move(a));
            continue;
          }
        }
        crop &= cv::Rect(0, 0, img.cols, img.rows);
        cv::Mat c;
        cv::resize(img(crop), c, cv::Size(out_w, out_h), 0, 0, cv::INTER_AREA);
        a.texture = from_mat(c);
        cv::Mat m;
        cv::flip(c, m, 1);
        a.mirrored = from_mat(m);
        faces.push_back(std::move(a));
      }
    } catch (const std::exception& e) {
      error = std::string("sim face assets: ") + e.what() + " (set ATT_SIM_ASSETS?)";
      faces.clear();
    }
  });
  if (!error.empty()) throw std::runtime_error(error);
  return faces;
}

}  // namespace att::sim
