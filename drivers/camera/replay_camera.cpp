#include "drivers/camera/replay_camera.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <thread>

#include "drivers/camera/pcd_frame.hpp"

namespace att::drivers::camera {
namespace fs = std::filesystem;

std::vector<std::string> list_frames(const std::string& folder, const std::vector<std::string>& extensions,
                                     const std::string& prefix) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw std::runtime_error(folder + ": not a folder");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    const std::string name = e.path().filename().string();
    if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) continue;
    if (!prefix.empty() && name.rfind(prefix, 0) != 0) continue;
    out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void ReplayBase::load_stamps(const std::vector<std::string>& files) {
  stamps_s_.clear();
  const fs::path csv = fs::path(p_.folder) / "stamps.csv";
  std::map<std::string, double> by_name;
  if (fs::exists(csv)) {
    std::ifstream in(csv);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      const auto comma = line.find(',');
      if (comma == std::string::npos) continue;
      try {
        by_name[line.substr(0, comma)] = std::stod(line.substr(comma + 1));
      } catch (const std::exception&) {
        if (n > 1) throw std::runtime_error(csv.string() + ":" + std::to_string(n) + ": bad stamp");
      }
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto it = by_name.find(fs::path(files[i]).filename().string());
    stamps_s_.push_back(it != by_name.end() ? it->second : static_cast<double>(i) / p_.rate_hz);
  }
}

long ReplayBase::next_index(std::size_t count, hal::Duration timeout) {
  if (count == 0) return -2;
  if (next_ >= count) {
    if (!p_.loop) return -2;
    next_ = 0;
    started_ = false;
  }
  if (!started_) {
    t_start_ = hal::Clock::now() - hal::from_seconds(stamps_s_[next_] - stamps_s_[0]);
    started_ = true;
  }
  if (p_.realtime) {
    const hal::Time due = t_start_ + hal::from_seconds(stamps_s_[next_] - stamps_s_[0]);
    const hal::Time now = hal::Clock::now();
    if (due > now + timeout) {
      std::this_thread::sleep_for(timeout);
      return -1;
    }
    std::this_thread::sleep_until(due);
  }
  return static_cast<long>(next_++);
}

ReplayColourCamera::ReplayColourCamera(ReplayParams p) : ReplayBase(std::move(p)) {}

void ReplayColourCamera::configure() {
  files_ = list_frames(p_.folder, {".png", ".jpg", ".jpeg"});
  if (files_.empty()) throw std::runtime_error(p_.folder + ": no .png/.jpg frames");
  load_stamps(files_);
  health_.set(hal::HealthState::kOk);
}

hal::ReadStatus ReplayColourCamera::read(hal::ColourImage& out, hal::Duration timeout) {
  const long i = next_index(files_.size(), timeout);
  if (i == -1) return hal::ReadStatus::kTimeout;
  if (i == -2) return hal::ReadStatus::kEnd;
  const cv::Mat img = cv::imread(files_[static_cast<std::size_t>(i)], cv::IMREAD_COLOR);
  if (img.empty()) {
    ++errors_;
    health_.set(hal::HealthState::kDegraded, files_[static_cast<std::size_t>(i)] + ": cannot decode");
    return hal::ReadStatus::kError;
  }
  out.header.stamp = hal::Clock::now();
  out.header.frame_id = p_.frame_id;
  out.header.seq = seq_++;
  out.intrinsics.width = img.cols;
  out.intrinsics.height = img.rows;
  if (p_.fx > 0) {
    out.intrinsics.fx = p_.fx;
    out.intrinsics.fy = p_.fy > 0 ? p_.fy : p_.fx;
    out.intrinsics.cx = p_.cx;
    out.intrinsics.cy = p_.cy;
  }
  out.bgr.assign(img.data, img.data + img.total() * 3);
  ++samples_;
  return hal::ReadStatus::kOk;
}

ReplayTofCamera::ReplayTofCamera(ReplayParams p) : ReplayBase(std::move(p)) {}

void ReplayTofCamera::configure() {
  files_ = list_frames(p_.folder, {".pcd"});
  amplitude_.clear();
  if (files_.empty()) {
    files_ = list_frames(p_.folder, {".png"}, "depth_");
    for (const auto& f : files_) {
      std::string a = f;
      a.replace(a.rfind("depth_"), 6, "amplitude_");
      if (!fs::exists(a)) throw std::runtime_error(f + ": no matching amplitude_ file");
      amplitude_.push_back(a);
    }
    if (!files_.empty() && p_.fx <= 0) throw std::runtime_error(p_.folder + ": depth PNG recordings need fx/fy/cx/cy");
  }
  if (files_.empty()) throw std::runtime_error(p_.folder + ": no .pcd or depth_*.png frames");
  load_stamps(files_);
  health_.set(hal::HealthState::kOk);
}

hal::ReadStatus ReplayTofCamera::read(hal::TofFrame& out, hal::Duration timeout) {
  const long i = next_index(files_.size(), timeout);
  if (i == -1) return hal::ReadStatus::kTimeout;
  if (i == -2) return hal::ReadStatus::kEnd;
  const std::string& f = files_[static_cast<std::size_t>(i)];
  try {
    if (amplitude_.empty()) {
      load_pcd_as_tof(f, out);
    } else {
      const cv::Mat d = cv::imread(f, cv::IMREAD_UNCHANGED);
      const cv::Mat a = cv::imread(amplitude_[static_cast<std::size_t>(i)], cv::IMREAD_UNCHANGED);
      if (d.empty() || d.type() != CV_16UC1) throw std::runtime_error(f + ": not a 16-bit depth PNG");
      if (a.empty() || a.size() != d.size() || a.channels() != 1) throw std::runtime_error(f + ": amplitude does not match");
      out.intrinsics = {d.cols, d.rows, p_.fx, p_.fy > 0 ? p_.fy : p_.fx, p_.cx, p_.cy, 0, 0};
      out.depth_m.resize(d.total());
      out.amplitude.resize(d.total());
      for (std::size_t k = 0; k < d.total(); ++k) out.depth_m[k] = d.at<std::uint16_t>(static_cast<int>(k)) / 1000.f;
      cv::Mat af;
      a.convertTo(af, CV_32F);
      std::copy(af.begin<float>(), af.end<float>(), out.amplitude.begin());
      out.amplitude_max = a.depth() == CV_16U ? 65535.f : 255.f;
    }
  } catch (const std::exception& e) {
    ++errors_;
    health_.set(hal::HealthState::kDegraded, e.what());
    return hal::ReadStatus::kError;
  }
  out.header.stamp = hal::Clock::now();
  out.header.frame_id = p_.frame_id;
  out.header.seq = seq_++;
  ++samples_;
  return hal::ReadStatus::kOk;
}

}  // namespace att::drivers::camera
