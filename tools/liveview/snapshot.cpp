// liveview-snapshot: a picture of what the Foxglove live view shows, drawn from the live
// view's own channels (docs/liveview.md). Connects to a running attentiond's Foxglove
// server as a client (tools/liveview/ws_client.*), subscribes to the scans, the ToF
// cloud, /tf, /persons, /gestures, the colour image and /events, decodes them with
// drivers/ros2msg, and at simulated (or wall) time --at renders a top view of the odom
// frame (grid, robot, both scans, the ToF cloud coloured by height, the person markers
// with their ids and velocities, pointing rays, targets and shown objects) beside the
// colour image and the last event lines; writes it as PNG.
//   liveview-snapshot --at SEC --out FILE.png [--port 8765] [--host 127.0.0.1] [--timeout SEC]
//                     [--view XMIN,XMAX,YMIN,YMAX]
// tools/liveview/demo-picture.sh makes docs/img/liveview-demo.png with it.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <thread>
#include <cstdio>
#include <deque>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "drivers/ros2msg/messages.hpp"
#include "tools/common/cli.hpp"
#include "tools/liveview/ws_client.hpp"

namespace {

using json = nlohmann::json;
namespace r2 = att::ros2msg;

[[noreturn]] void die(const std::string& why) {
  std::fprintf(stderr, "liveview-snapshot: error: %s\n", why.c_str());
  std::exit(1);
}

struct Tf {
  std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> parent;  // child -> (parent, T)
  void add(const r2::TFMessage& m) {
    for (const auto& t : m.transforms) {
      Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
      x.translation() = Eigen::Vector3d(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z);
      x.linear() = Eigen::Quaterniond(t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
                                      t.transform.rotation.z).toRotationMatrix();
      parent[t.child_frame_id] = {t.header.frame_id, x};
    }
  }
  /// frame -> odom, if the chain is known
  bool to_odom(std::string f, Eigen::Isometry3d& out) const {
    out = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 16 && f != "odom"; ++i) {
      const auto it = parent.find(f);
      if (it == parent.end()) return false;
      out = it->second.second * out;
      f = it->second.first;
    }
    return f == "odom";
  }
};

struct View {
  double xmin = -2.2, xmax = 6.4, ymin = -3.3, ymax = 3.3;
  int w = 860, h = 660;
  double s() const { return std::min(w / (xmax - xmin), h / (ymax - ymin)); }
  // odom x to the right, y up
  cv::Point px(double x, double y) const {
    return {static_cast<int>((x - xmin) * s()), static_cast<int>(h - (y - ymin) * s())};
  }
};

cv::Scalar bgr(const r2::ColorRGBA& c) { return cv::Scalar(255 * c.b, 255 * c.g, 255 * c.r); }

}  // namespace

int main(int argc, char** argv) {
  std::string host = "127.0.0.1", out;
  int port = 8765;
  double at = -1, timeout = 60;
  View v;
  try {
    for (att::tools::ArgCursor args(argc, argv); args.next();) {
      const std::string& a = args.option();
      if (a == "--help" || a == "-h") {
        std::printf(
            "usage: liveview-snapshot --at SEC --out FILE.png [--port 8765] [--host 127.0.0.1] [--timeout SEC]\n"
            "                         [--view XMIN,XMAX,YMIN,YMAX]\n"
            "Draws what attentiond's Foxglove live view shows at log time SEC (simulated time in fake\n"
            "mode) from its channels: top view of the odom frame, the colour image, the last events.\n");
        return 0;
      } else if (a == "--at") {
        at = args.real();
      } else if (a == "--out") {
        out = args.value();
      } else if (a == "--port") {
        port = args.integer();
      } else if (a == "--host") {
        host = args.value();
      } else if (a == "--timeout") {
        timeout = args.real();
      } else if (a == "--view") {
        char c;
        std::istringstream s(args.value());
        if (!(s >> v.xmin >> c >> v.xmax >> c >> v.ymin >> c >> v.ymax) || v.xmin >= v.xmax || v.ymin >= v.ymax)
          die("--view needs XMIN,XMAX,YMIN,YMAX");
      } else {
        die("unknown option " + a);
      }
    }
  } catch (const std::invalid_argument& e) {
    die(e.what());
  }
  if (at < 0 || out.empty()) die("--at SEC and --out FILE.png are required (--help)");

  std::unique_ptr<att::tools::WsClient> ws;
  const auto t_start = std::chrono::steady_clock::now();
  const auto deadline = t_start + std::chrono::duration<double>(timeout);
  while (!ws) {
    try {
      ws = std::make_unique<att::tools::WsClient>(host, port);
    } catch (const std::exception& e) {
      if (std::chrono::steady_clock::now() > deadline) die(std::string("cannot connect: ") + e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  std::map<std::uint32_t, std::string> topic;  // channel id (= our subscription id) -> topic
  Tf tf;
  r2::LaserScan scan[2];
  bool have_scan[2] = {false, false};
  r2::PointCloud2 cloud;
  cv::Mat image;
  std::map<std::pair<std::string, int>, r2::Marker> markers;
  std::deque<std::string> events;
  std::uint64_t now_ns = 0;
  std::vector<std::uint8_t> msg;
  bool binary = false;
  while (now_ns < static_cast<std::uint64_t>(at * 1e9)) {
    if (std::chrono::steady_clock::now() > deadline) die("timed out before log time " + std::to_string(at) + " s");
    if (!ws->read(msg, binary, 500)) {
      if (ws->closed()) die("the server closed the connection");
      continue;
    }
    if (!binary) {
      const json j = json::parse(msg.begin(), msg.end(), nullptr, false);
      if (j.is_discarded() || j.value("op", "") != "advertise") continue;
      json sub{{"op", "subscribe"}, {"subscriptions", json::array()}};
      for (const auto& c : j["channels"]) {
        const auto id = c["id"].get<std::uint32_t>();
        const std::string t = c["topic"].get<std::string>();
        if (c["encoding"] != "cdr" || t == "/joint_states" || t == "/odom") continue;
        topic[id] = t;
        sub["subscriptions"].push_back({{"id", id}, {"channelId", id}});
      }
      ws->send_text(sub.dump());
      continue;
    }
    if (msg.size() == 9 && msg[0] == 0x02) {
      std::memcpy(&now_ns, msg.data() + 1, 8);
      continue;
    }
    att::tools::MessageData md;
    if (!att::tools::parse_message_data(msg, md)) continue;
    const auto it = topic.find(md.subscription);
    if (it == topic.end()) continue;
    const std::string& t = it->second;
    try {
      if (t == "/scan_low" || t == "/scan_high") {
        const int k = t == "/scan_low" ? 0 : 1;
        r2::decode(md.data, md.size, scan[k]);
        have_scan[k] = true;
      } else if (t == "/tof/points") {
        r2::decode(md.data, md.size, cloud);
      } else if (t == "/tf") {
        r2::TFMessage m;
        r2::decode(md.data, md.size, m);
        tf.add(m);
      } else if (t == "/persons" || t == "/gestures") {
        r2::MarkerArray m;
        r2::decode(md.data, md.size, m);
        for (auto& mk : m.markers) {
          const auto key = std::make_pair(mk.ns, mk.id);
          if (mk.action == r2::Marker::DELETE) markers.erase(key);
          else if (mk.action == r2::Marker::DELETEALL) markers.clear();
          else markers[key] = std::move(mk);
        }
      } else if (t == "/colour/image/compressed") {
        r2::CompressedImage m;
        r2::decode(md.data, md.size, m);
        image = cv::imdecode(m.data, cv::IMREAD_COLOR);
      } else if (t == "/events") {
        r2::Log l;
        r2::decode(md.data, md.size, l);
        events.push_back(l.msg);
        if (events.size() > 7) events.pop_front();
      }
    } catch (const std::exception& e) {
      die("cannot decode " + t + ": " + e.what());
    }
  }

  // ---- the picture ----
  const int side = 520;
  cv::Mat canvas(v.h + 40, v.w + side, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::Mat top = canvas(cv::Rect(0, 40, v.w, v.h));
  for (int x = static_cast<int>(std::ceil(v.xmin)); x <= v.xmax; ++x)
    cv::line(top, v.px(x, v.ymin), v.px(x, v.ymax), cv::Scalar(60, 60, 60), 1);
  for (int y = static_cast<int>(std::ceil(v.ymin)); y <= v.ymax; ++y)
    cv::line(top, v.px(v.xmin, y), v.px(v.xmax, y), cv::Scalar(60, 60, 60), 1);
  // ToF cloud, coloured by height (0 .. 2 m), every second point
  Eigen::Isometry3d T;
  if (!cloud.data.empty() && tf.to_odom(cloud.header.frame_id, T)) {
    for (std::size_t i = 0; i + 16 <= cloud.data.size(); i += 2 * cloud.point_step) {
      float p[3];
      std::memcpy(p, cloud.data.data() + i, sizeof p);
      if (!(p[2] == p[2])) continue;
      const Eigen::Vector3d q = T * Eigen::Vector3d(p[0], p[1], p[2]);
      cv::Mat hue(1, 1, CV_8UC1, cv::Scalar(std::clamp(q.z() / 2.0, 0.0, 1.0) * 255));
      cv::Mat c;
      cv::applyColorMap(hue, c, cv::COLORMAP_TURBO);
      const cv::Vec3b col = c.at<cv::Vec3b>(0, 0);
      cv::circle(top, v.px(q.x(), q.y()), 1, cv::Scalar(col[0], col[1], col[2]), cv::FILLED);
    }
  }
  // scans: legs orange, torsos cyan
  const cv::Scalar scan_col[2] = {cv::Scalar(0, 140, 255), cv::Scalar(255, 200, 0)};
  for (int k = 0; k < 2; ++k) {
    if (!have_scan[k] || !tf.to_odom(scan[k].header.frame_id, T)) continue;
    const auto& s = scan[k];
    for (std::size_t i = 0; i < s.ranges.size(); ++i) {
      const float r = s.ranges[i];
      if (!(r >= s.range_min && r <= s.range_max)) continue;
      const double a = s.angle_min + static_cast<double>(i) * s.angle_increment;
      const Eigen::Vector3d q = T * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0);
      cv::circle(top, v.px(q.x(), q.y()), 2, scan_col[k], cv::FILLED);
    }
  }
  // the robot
  if (tf.to_odom("base_link", T)) {
    const Eigen::Vector3d c = T.translation(), f = T * Eigen::Vector3d(0.45, 0, 0);
    cv::circle(top, v.px(c.x(), c.y()), static_cast<int>(0.3 * v.s()), cv::Scalar(200, 200, 200), 2);
    cv::arrowedLine(top, v.px(c.x(), c.y()), v.px(f.x(), f.y()), cv::Scalar(200, 200, 200), 2);
    Eigen::Isometry3d H;
    if (tf.to_odom("tof_optical", H)) {  // the ToF camera's viewing direction (optical z)
      const Eigen::Vector3d o = H.translation(), z = H * Eigen::Vector3d(0, 0, 1.2);
      cv::line(top, v.px(o.x(), o.y()), v.px(z.x(), z.y()), cv::Scalar(120, 220, 120), 1);
    }
  }
  // markers
  for (const auto& [key, m] : markers) {
    const auto& p = m.pose.position;
    if (m.type == r2::Marker::CYLINDER || m.type == r2::Marker::SPHERE) {
      cv::circle(top, v.px(p.x, p.y), std::max(3, static_cast<int>(0.5 * m.scale.x * v.s())), bgr(m.color),
                 m.type == r2::Marker::CYLINDER ? 2 : cv::FILLED);
    } else if (m.type == r2::Marker::CUBE) {
      cv::rectangle(top, v.px(p.x - m.scale.x / 2, p.y - m.scale.y / 2), v.px(p.x + m.scale.x / 2, p.y + m.scale.y / 2),
                    bgr(m.color), cv::FILLED);
    } else if (m.type == r2::Marker::ARROW && m.points.size() == 2) {
      const int thick = m.ns == "pointing_rays" ? 3 : 1;
      cv::arrowedLine(top, v.px(m.points[0].x, m.points[0].y), v.px(m.points[1].x, m.points[1].y), bgr(m.color), thick,
                      cv::LINE_AA, 0, m.ns == "pointing_rays" ? 0.05 : 0.2);
    } else if (m.type == r2::Marker::TEXT_VIEW_FACING) {
      cv::putText(top, m.text, v.px(p.x, p.y) + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.5, bgr(m.color), 1, cv::LINE_AA);
    }
  }
  char title[200];
  std::snprintf(title, sizeof title, "attentiond live view (Foxglove channels) at t = %.1f s: top view of odom, 1 m grid",
                static_cast<double>(now_ns) * 1e-9);
  cv::putText(canvas, title, {10, 27}, cv::FONT_HERSHEY_SIMPLEX, 0.65, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  // the image and the events on the right
  int y = 50;
  if (!image.empty()) {
    cv::Mat small;
    const double f = (side - 20.0) / image.cols;
    cv::resize(image, small, cv::Size(), f, f, cv::INTER_AREA);
    small.copyTo(canvas(cv::Rect(v.w + 10, y, small.cols, small.rows)));
    cv::putText(canvas, "/colour/image/compressed", {v.w + 10, y + small.rows + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
    y += small.rows + 50;
  }
  cv::putText(canvas, "/events", {v.w + 10, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  for (const auto& e : events) {
    y += 20;
    std::string line = e.size() > 66 ? e.substr(0, 63) + "..." : e;
    cv::putText(canvas, line, {v.w + 10, y}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(220, 220, 220), 1, cv::LINE_AA);
  }
  y += 40;
  const char* legend[] = {"orange dots: /scan_low (legs)   cyan dots: /scan_high (torsos)",
                          "coloured dots: /tof/points by height (blue 0 m .. red 2 m)",
                          "circles: /persons (green verified, grey candidate), id, velocity",
                          "thick arrow: pointing ray (/gestures), red disc: its target"};
  for (const char* l : legend) {
    cv::putText(canvas, l, {v.w + 10, y}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(180, 180, 180), 1, cv::LINE_AA);
    y += 18;
  }
  if (!cv::imwrite(out, canvas)) die("cannot write " + out);
  std::fprintf(stderr, "liveview-snapshot: wrote %s (t = %.2f s, %zu markers, %zu events)\n", out.c_str(),
               static_cast<double>(now_ns) * 1e-9, markers.size(), events.size());
  std::printf("{\"file\":\"%s\",\"t_s\":%.3f,\"markers\":%zu}\n", out.c_str(), static_cast<double>(now_ns) * 1e-9,
              markers.size());
  return 0;
}
