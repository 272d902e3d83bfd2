#include "drivers/camera/factory.hpp"

#include "drivers/camera/replay_camera.hpp"
#include "drivers/camera/v4l2_colour.hpp"

namespace att::drivers::camera {
namespace {
void read_calibration(config::Reader& r, double& fx, double& fy, double& cx, double& cy) {
  fx = r.get_double("fx", 0, 0, 1e5, "px", "focal length x (0 = from the field of view)");
  fy = r.get_double("fy", 0, 0, 1e5, "px", "focal length y (0 = fx)");
  cx = r.get_double("cx", 0, 0, 1e5, "px", "principal point x");
  cy = r.get_double("cy", 0, 0, 1e5, "px", "principal point y");
}
ReplayParams read_replay(config::Reader& r, const std::string& frame_id) {
  ReplayParams p;
  p.frame_id = frame_id;
  p.folder = r.get_string("folder", "", "folder with the recorded frames");
  if (p.folder.empty()) r.fail("folder", "a replay camera needs a folder");
  p.rate_hz = r.get_double("rate_hz", p.rate_hz, 0.1, 200, "Hz", "frame rate when there is no stamps.csv");
  p.loop = r.get_bool("loop", p.loop, "start over at the end");
  p.realtime = r.get_bool("realtime", p.realtime, "pace by the recorded times");
  read_calibration(r, p.fx, p.fy, p.cx, p.cy);
  r.finish();
  return p;
}
}  // namespace

std::unique_ptr<hal::ColourCamera> make_v4l2_colour(config::Reader& r, const std::string& frame_id) {
  V4l2Params p;
  p.frame_id = frame_id;
  p.device = r.get_string("device", p.device, "V4L2 device node");
  p.width = r.get_int("width", p.width, 16, 8192, "px", "image width");
  p.height = r.get_int("height", p.height, 16, 8192, "px", "image height");
  p.rate_hz = r.get_double("rate_hz", p.rate_hz, 1, 240, "Hz", "frame rate");
  p.exposure = r.get_double("exposure", p.exposure, -1, 1e6, "100us", "fixed exposure (-1 = auto)");
  p.hfov_deg = r.get_double("hfov_deg", p.hfov_deg, 10, 170, "deg", "horizontal field of view (uncalibrated)");
  read_calibration(r, p.fx, p.fy, p.cx, p.cy);
  p.reconnect_max_s = r.get_double("reconnect_max_s", p.reconnect_max_s, 0.1, 60, "s", "longest reconnect back-off");
  r.finish();
  return std::make_unique<V4l2ColourCamera>(p);
}

std::unique_ptr<hal::ColourCamera> make_replay_colour(config::Reader& r, const std::string& frame_id) {
  return std::make_unique<ReplayColourCamera>(read_replay(r, frame_id));
}

std::unique_ptr<hal::TofCamera> make_replay_tof(config::Reader& r, const std::string& frame_id) {
  return std::make_unique<ReplayTofCamera>(read_replay(r, frame_id));
}

}  // namespace att::drivers::camera
