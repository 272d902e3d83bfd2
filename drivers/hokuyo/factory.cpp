#include "drivers/hokuyo/factory.hpp"

namespace att::drivers::hokuyo {

HokuyoParams read_params(config::Reader& r, const std::string& frame_id) {
  HokuyoParams p;
  p.frame_id = frame_id;
  p.transport = r.get_string("transport", p.transport, "how the scanner is connected", {"tcp", "serial"});
  p.host = r.get_string("host", p.host, "scanner address (Ethernet models)");
  p.port = r.get_int("port", p.port, 1, 65535, "", "scanner TCP port");
  p.device = r.get_string("device", p.device, "serial device (USB models)");
  p.baud = r.get_int("baud", p.baud, 9600, 921600, "baud", "serial bit rate");
  p.intensities = r.get_bool("intensities", p.intensities, "stream ranges with intensities (ME) rather than MD");
  p.start_step = r.get_int("start_step", p.start_step, -1, 10000, "step", "first step (-1 = sensor's AMIN)");
  p.end_step = r.get_int("end_step", p.end_step, -1, 10000, "step", "last step (-1 = sensor's AMAX)");
  p.cluster = r.get_int("cluster", p.cluster, 1, 99, "steps", "steps merged into one beam");
  p.command_timeout_s = r.get_double("command_timeout_s", p.command_timeout_s, 0.05, 10, "s", "reply timeout");
  p.stall_timeout_s = r.get_double("stall_timeout_s", p.stall_timeout_s, 0.1, 10, "s",
                                   "no scan for this long = sensor stopped streaming");
  p.reconnect_max_s = r.get_double("reconnect_max_s", p.reconnect_max_s, 0.1, 60, "s", "longest reconnect back-off");
  return p;
}

std::unique_ptr<hal::LaserScanner> make_hokuyo_laser(config::Reader& r, const std::string& frame_id) {
  HokuyoParams p = read_params(r, frame_id);
  r.finish();
  auto stream = p.transport == "tcp" ? make_tcp_stream(p.host, p.port) : make_serial_stream(p.device, p.baud);
  return std::make_unique<HokuyoLaser>(std::move(p), std::move(stream));
}

}  // namespace att::drivers::hokuyo
