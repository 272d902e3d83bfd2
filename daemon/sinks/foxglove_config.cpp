#include "daemon/sinks/foxglove_config.hpp"

#include <arpa/inet.h>

#include <stdexcept>

namespace att::daemon {
namespace {

// "localhost" is 127.0.0.1 (no name lookup); anything else must be a dotted IPv4 address
bool normalise_ipv4(std::string& addr) {
  if (addr == "localhost") addr = "127.0.0.1";
  in_addr a{};
  return ::inet_pton(AF_INET, addr.c_str(), &a) == 1;
}

}  // namespace

void read(config::Reader& r, FoxgloveParams& p) {
  p.enabled = r.get_bool("enabled", p.enabled, "Foxglove WebSocket live view (docs/liveview.md); --foxglove ADDR:PORT turns it on");
  p.address = r.get_string("address", p.address, "IPv4 address to listen on (127.0.0.1: this machine only)");
  p.port = r.get_int("port", p.port, 0, 65535, "", "TCP port (0: any free port, status says which)");
  p.cloud_rate_hz = r.get_double("cloud_rate_hz", p.cloud_rate_hz, 0, 60, "Hz", "ToF point cloud (PointCloud2) at most this often; 0 = off");
  p.image_rate_hz = r.get_double("image_rate_hz", p.image_rate_hz, 0, 60, "Hz", "colour image (CompressedImage JPEG) at most this often; 0 = off");
  p.jpeg_quality = r.get_int("jpeg_quality", p.jpeg_quality, 1, 100, "", "JPEG quality of the colour image");
  p.tf_rate_hz = r.get_double("tf_rate_hz", p.tf_rate_hz, 1, 200, "Hz", "/tf and /joint_states at most this often");
  p.markers_rate_hz = r.get_double("markers_rate_hz", p.markers_rate_hz, 1, 200, "Hz", "person markers at most this often");
  p.diagnostics_rate_hz = r.get_double("diagnostics_rate_hz", p.diagnostics_rate_hz, 0.1, 10, "Hz", "/diagnostics (the status result) this often");
  p.max_clients = r.get_int("max_clients", p.max_clients, 1, 64, "", "connections beyond this are refused");
  p.client_queue_messages = r.get_int("client_queue_messages", p.client_queue_messages, 8, 65536, "",
                                      "per client: beyond this many queued messages the big channels (scans, cloud, image) drop their oldest");
  p.client_queue_kib = r.get_int("client_queue_kib", p.client_queue_kib, 64, 1 << 20, "KiB",
                                 "per client: beyond this many queued bytes the big channels drop their oldest");
  p.client_hard_limit_kib = r.get_int("client_hard_limit_kib", p.client_hard_limit_kib, 128, 1 << 21, "KiB",
                                      "per client: beyond this many queued bytes the client is not reading and is disconnected");
  p.max_incoming_kib = r.get_int("max_incoming_kib", p.max_incoming_kib, 1, 65536, "KiB",
                                 "a client message larger than this closes its connection");
  if (p.client_hard_limit_kib <= p.client_queue_kib)
    r.fail("client_hard_limit_kib", "must be larger than client_queue_kib");
  if (!normalise_ipv4(p.address)) r.fail("address", "not an IPv4 address: '" + p.address + "'");
}

void apply_listen_flag(const std::string& flag, FoxgloveParams& p) {
  const auto colon = flag.rfind(':');
  std::string addr = colon == std::string::npos ? "" : flag.substr(0, colon);
  const std::string port = colon == std::string::npos ? flag : flag.substr(colon + 1);
  std::size_t used = 0;
  int n = -1;
  try {
    n = std::stoi(port, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (port.empty() || used != port.size() || n < 0 || n > 65535)
    throw std::invalid_argument("--foxglove needs ADDR:PORT (e.g. 127.0.0.1:8765), got '" + flag + "'");
  if (!addr.empty()) {
    if (!normalise_ipv4(addr))
      throw std::invalid_argument("--foxglove: not an IPv4 address: '" + addr + "'");
    p.address = addr;
  }
  p.port = n;
  p.enabled = true;
}

}  // namespace att::daemon
