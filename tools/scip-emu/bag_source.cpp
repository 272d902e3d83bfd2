#include "tools/scip-emu/bag_source.hpp"

#include <cmath>
#include <stdexcept>

#include "drivers/replay/rosbag.hpp"

namespace att::tools {

std::shared_ptr<const BagScans> load_bag_scans(const std::string& path, const std::string& topic) {
  using namespace drivers::replay;
  BagReader bag(path);
  if (!is_laser_scan_type(bag.topic_type(topic))) {
    throw std::runtime_error(path + ": no sensor_msgs/LaserScan topic '" + topic + "'");
  }
  auto out = std::make_shared<BagScans>();
  std::vector<std::uint8_t> bytes;
  RosLaserScan m;
  for (const auto& ref : bag.messages({topic})) {
    bag.read(ref, bytes);
    deserialize(bytes.data(), bytes.size(), m);
    if (out->ranges_mm.empty()) {
      if (!(m.angle_increment > 0) || m.ranges.empty()) throw std::runtime_error(path + ": bad first scan");
      auto& p = out->model.params;
      p.model = "BAG-REPLAY";
      p.ares = static_cast<int>(std::lround(2 * M_PI / m.angle_increment));
      p.amin = 0;
      p.amax = static_cast<int>(m.ranges.size()) - 1;
      p.afrt = static_cast<int>(std::lround(-m.angle_min / m.angle_increment));
      p.dmin_mm = std::max(2, static_cast<int>(std::lround(m.range_min * 1000)));
      p.dmax_mm = static_cast<int>(std::lround(m.range_max * 1000));
      p.scan_rpm = 2400;
      out->model.product = "bag replay of " + path;
      out->angle_min_rad = m.angle_min;
      out->angle_increment_rad = m.angle_increment;
    }
    if (!out->ranges_mm.empty() && m.ranges.size() != out->ranges_mm[0].size()) {
      throw std::runtime_error(path + ": scans with different beam counts");
    }
    std::vector<std::uint32_t> r(m.ranges.size()), in(m.ranges.size(), 0);
    for (std::size_t i = 0; i < m.ranges.size(); ++i) {
      const float x = m.ranges[i];
      r[i] = (std::isfinite(x) && x >= m.range_min && x <= m.range_max) ? static_cast<std::uint32_t>(std::lround(x * 1000.f)) : 1;
      if (i < m.intensities.size() && std::isfinite(m.intensities[i]) && m.intensities[i] > 0)
        in[i] = static_cast<std::uint32_t>(m.intensities[i]);
    }
    out->ranges_mm.push_back(std::move(r));
    out->intensities.push_back(std::move(in));
    out->stamps_s.push_back(m.header.stamp.seconds());
  }
  if (out->ranges_mm.empty()) throw std::runtime_error(path + ": topic '" + topic + "' has no scans");
  return out;
}

drivers::hokuyo::ScanSource bag_scan_source(std::shared_ptr<const BagScans> scans) {
  return [scans](std::uint64_t seq, double, std::vector<std::uint32_t>& r, std::vector<std::uint32_t>& in) {
    const std::size_t k = seq % scans->ranges_mm.size();
    const auto& src = scans->ranges_mm[k];
    const auto& si = scans->intensities[k];
    for (std::size_t i = 0; i < r.size() && i < src.size(); ++i) {
      r[i] = src[i];
      in[i] = si[i];
    }
  };
}

}  // namespace att::tools
