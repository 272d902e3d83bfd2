#include "drivers/camera/pcd_frame.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>
#include <stdexcept>

namespace att::drivers::camera {
namespace {

// PCL 1.13's reader crashes on some malformed files, so the header and the data size are
// checked here first; whatever passes is well-formed enough for PCL.
void check_pcd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::map<std::string, std::vector<std::string>> h;
  std::string line;
  std::size_t header_bytes = 0;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    header_bytes += line.size() + 1;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key, v;
    ss >> key;
    while (ss >> v) h[key].push_back(v);
    if (key == "DATA") break;
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"}) {
    if (!h.count(k) || h[k].empty()) throw std::runtime_error(path + ": not a PCD file (no " + k + " line)");
  }
  const std::size_t nf = h["FIELDS"].size();
  if (h["SIZE"].size() != nf || h["TYPE"].size() != nf || (h.count("COUNT") && h["COUNT"].size() != nf)) {
    throw std::runtime_error(path + ": FIELDS/SIZE/TYPE/COUNT disagree");
  }
  std::size_t point_bytes = 0;
  try {
    for (std::size_t i = 0; i < nf; ++i) {
      const std::size_t c = h.count("COUNT") ? std::stoul(h["COUNT"][i]) : 1;
      point_bytes += std::stoul(h["SIZE"][i]) * c;
    }
    const std::size_t w = std::stoul(h["WIDTH"][0]), hh = std::stoul(h["HEIGHT"][0]), pts = std::stoul(h["POINTS"][0]);
    if (w * hh != pts || pts == 0 || pts > 100'000'000) throw std::runtime_error("");
    in.seekg(0, std::ios::end);
    const std::size_t file_bytes = static_cast<std::size_t>(in.tellg());
    const std::string& data = h["DATA"][0];
    if (data == "binary" && file_bytes < header_bytes + pts * point_bytes) {
      throw std::runtime_error(path + ": truncated (binary data shorter than " + std::to_string(pts) + " points)");
    }
    if (data == "binary_compressed") {
      in.seekg(static_cast<std::streamoff>(header_bytes));
      std::uint32_t sizes[2] = {0, 0};
      in.read(reinterpret_cast<char*>(sizes), sizeof sizes);
      if (!in || file_bytes < header_bytes + 8 + sizes[0] || sizes[1] != pts * point_bytes) {
        throw std::runtime_error(path + ": truncated or corrupt compressed data");
      }
    } else if (data != "binary" && data != "ascii") {
      throw std::runtime_error(path + ": unknown DATA type '" + data + "'");
    }
  } catch (const std::logic_error&) {
    throw std::runtime_error(path + ": bad numbers in the PCD header");
  }
}

}  // namespace

void load_pcd_as_tof(const std::string& path, hal::TofFrame& out) {
  check_pcd(path);
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.read(path, blob) < 0) throw std::runtime_error(path + ": cannot read PCD file");
  if (blob.height <= 1) throw std::runtime_error(path + ": cloud is not organised (height 1)");
  bool has_rgb = false, has_i = false, has_xyz = false;
  for (const auto& f : blob.fields) {
    has_rgb |= f.name == "rgb" || f.name == "rgba";
    has_i |= f.name == "intensity";
    has_xyz |= f.name == "z";
  }
  if (!has_xyz) throw std::runtime_error(path + ": cloud has no x/y/z fields");
  const int w = static_cast<int>(blob.width), h = static_cast<int>(blob.height);
  out.intrinsics.width = w;
  out.intrinsics.height = h;
  out.depth_m.assign(static_cast<std::size_t>(w) * h, 0.f);
  out.amplitude.assign(static_cast<std::size_t>(w) * h, 0.f);

  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(blob, xyz);
  if (has_rgb) {
    pcl::PointCloud<pcl::PointXYZRGBA> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (std::size_t i = 0; i < c.size(); ++i)
      out.amplitude[i] = 0.299f * c[i].r + 0.587f * c[i].g + 0.114f * c[i].b;
    out.amplitude_max = 255.f;
  } else if (has_i) {
    pcl::PointCloud<pcl::PointXYZI> c;
    pcl::fromPCLPointCloud2(blob, c);
    float mx = 1.f;
    for (std::size_t i = 0; i < c.size(); ++i) {
      out.amplitude[i] = std::isfinite(c[i].intensity) ? c[i].intensity : 0.f;
      mx = std::max(mx, out.amplitude[i]);
    }
    out.amplitude_max = mx;
  }
  // Fit u = fx * x/z + cx and v = fy * y/z + cy over the valid points.
  Eigen::Matrix2d Au = Eigen::Matrix2d::Zero(), Av = Eigen::Matrix2d::Zero();
  Eigen::Vector2d bu = Eigen::Vector2d::Zero(), bv = Eigen::Vector2d::Zero();
  std::size_t n = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = xyz.at(u, v);
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (!std::isfinite(p.z) || p.z <= 0) {
        out.amplitude[i] = 0.f;
        continue;
      }
      out.depth_m[i] = p.z;
      const double a = p.x / p.z, b = p.y / p.z;
      Au += Eigen::Vector2d(a, 1) * Eigen::Vector2d(a, 1).transpose();
      bu += Eigen::Vector2d(a, 1) * u;
      Av += Eigen::Vector2d(b, 1) * Eigen::Vector2d(b, 1).transpose();
      bv += Eigen::Vector2d(b, 1) * v;
      ++n;
    }
  }
  if (n < 100) throw std::runtime_error(path + ": fewer than 100 valid points");
  const Eigen::Vector2d su = Au.ldlt().solve(bu), sv = Av.ldlt().solve(bv);
  out.intrinsics.fx = su[0];
  out.intrinsics.cx = su[1];
  out.intrinsics.fy = sv[0];
  out.intrinsics.cy = sv[1];
}

}  // namespace att::drivers::camera
