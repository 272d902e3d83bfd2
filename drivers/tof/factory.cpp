#include "drivers/tof/factory.hpp"

#include "drivers/tof/openni2_tof.hpp"

namespace att::drivers::tof {

std::unique_ptr<hal::TofCamera> make_openni2_tof(config::Reader& r, const std::string& frame_id) {
  OpenNi2Params p;
  p.frame_id = frame_id;
  p.uri = r.get_string("uri", p.uri, "OpenNI2 device URI or .oni file (empty = first device)");
  p.width = r.get_int("width", p.width, 16, 4096, "px", "depth image width");
  p.height = r.get_int("height", p.height, 16, 4096, "px", "depth image height");
  p.rate_hz = r.get_double("rate_hz", p.rate_hz, 1, 120, "Hz", "frame rate");
  p.amplitude = r.get_bool("amplitude", p.amplitude, "open the IR stream as amplitude");
  p.hfov_deg = r.get_double("hfov_deg", p.hfov_deg, 10, 170, "deg", "field of view if the device reports none");
  p.reconnect_max_s = r.get_double("reconnect_max_s", p.reconnect_max_s, 0.1, 60, "s", "longest reconnect back-off");
  r.finish();
  return std::make_unique<OpenNi2Tof>(p);
}

}  // namespace att::drivers::tof
