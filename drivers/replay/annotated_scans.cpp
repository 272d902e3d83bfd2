#include "drivers/replay/annotated_scans.hpp"

#include <stdexcept>

#include "drivers/replay/rosbag.hpp"

namespace att::drivers::replay {

namespace {
hal::Time stamp_of(const RosHeader& h, const BagMessageRef& m) {
  return to_hal_time(h.stamp.is_zero() ? m.time : h.stamp);
}

std::string context(const BagReader& b, const BagMessageRef& m, const std::exception& e) {
  return b.path() + ": topic " + b.connection(m).topic + ": " + e.what();
}

std::vector<Eigen::Vector2d> points_of(const RosPoseArray& poses) {
  std::vector<Eigen::Vector2d> v;
  v.reserve(poses.poses.size());
  for (const auto& p : poses.poses) v.emplace_back(p.position.x(), p.position.y());
  return v;
}

void require_pose_array(const BagReader& bag, const std::string& topic) {
  if (!is_pose_array_type(bag.topic_type(topic)))
    throw std::runtime_error(bag.path() + ": no geometry_msgs/PoseArray topic '" + topic + "'");
}
}  // namespace

std::vector<std::vector<Eigen::Vector2d>> load_annotations(const std::string& bag_path, const std::string& topic) {
  BagReader bag(bag_path);
  require_pose_array(bag, topic);
  std::vector<std::vector<Eigen::Vector2d>> out;
  std::vector<std::uint8_t> buf;
  RosPoseArray poses;
  for (const auto& m : bag.messages()) {  // file order
    if (bag.connection(m).topic != topic) continue;
    bag.read(m, buf);
    try {
      deserialize(buf.data(), buf.size(), poses);
    } catch (const MessageError& e) {
      throw MessageError(context(bag, m, e));
    }
    out.push_back(points_of(poses));
  }
  return out;
}

std::vector<hal::LaserScan> load_scans(const std::string& bag_path, const std::vector<std::string>& topics) {
  BagReader bag(bag_path);
  std::vector<std::string> t = topics;
  if (t.empty()) {
    for (const auto& c : bag.connections())
      if (is_laser_scan_type(c.type)) t.push_back(c.topic);
  }
  for (const auto& name : t)
    if (!is_laser_scan_type(bag.topic_type(name)))
      throw std::runtime_error(bag_path + ": no sensor_msgs/LaserScan topic '" + name + "'");
  std::vector<hal::LaserScan> out;
  std::vector<std::uint8_t> buf;
  RosLaserScan msg;
  for (const auto& m : bag.messages(t)) {
    bag.read(m, buf);
    try {
      deserialize(buf.data(), buf.size(), msg);
    } catch (const MessageError& e) {
      throw MessageError(context(bag, m, e));
    }
    hal::LaserScan s;
    to_hal(msg, s);
    s.header.stamp = stamp_of(msg.header, m);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<AnnotatedScan> load_annotated_scans(const std::string& bag_path, const std::string& scan_topic,
                                                const std::string& annotation_topic) {
  BagReader bag(bag_path);
  if (!is_laser_scan_type(bag.topic_type(scan_topic)))
    throw std::runtime_error(bag_path + ": no sensor_msgs/LaserScan topic '" + scan_topic + "'");
  require_pose_array(bag, annotation_topic);
  std::vector<AnnotatedScan> out;
  std::vector<std::vector<Eigen::Vector2d>> ann;
  std::vector<std::uint8_t> buf;
  RosLaserScan scan;
  RosPoseArray poses;
  for (const auto& m : bag.messages()) {  // file order
    const std::string& topic = bag.connection(m).topic;
    if (topic != scan_topic && topic != annotation_topic) continue;
    bag.read(m, buf);
    try {
      if (topic == scan_topic) {
        deserialize(buf.data(), buf.size(), scan);
        AnnotatedScan a;
        to_hal(scan, a.scan);
        a.scan.header.stamp = stamp_of(scan.header, m);
        out.push_back(std::move(a));
      } else {
        deserialize(buf.data(), buf.size(), poses);
        ann.push_back(points_of(poses));
      }
    } catch (const MessageError& e) {
      throw MessageError(context(bag, m, e));
    }
  }
  if (ann.size() != out.size())
    throw std::runtime_error(bag_path + ": " + std::to_string(out.size()) + " scans but " +
                             std::to_string(ann.size()) + " annotation messages");
  for (std::size_t i = 0; i < out.size(); ++i) out[i].annotations_m = std::move(ann[i]);
  return out;
}

}  // namespace att::drivers::replay
