#pragma once
// Config of the Foxglove live view (docs/liveview.md). Section, every key optional:
//
//   foxglove:
//     enabled: false          # off in every shipped config; --foxglove ADDR:PORT turns it on
//     address: 127.0.0.1
//     port: 8765
//     cloud_rate_hz: 5        # ToF point cloud
//     image_rate_hz: 5        # colour image (JPEG)
//     jpeg_quality: 80
//     max_clients: 8
#include <cstdint>
#include <string>

#include "config/src/reader.hpp"

namespace att::daemon {

struct FoxgloveParams {
  bool enabled = false;
  std::string address = "127.0.0.1";
  int port = 8765;              ///< 0: any free port (status.sinks[].state.port says which)
  double cloud_rate_hz = 5;     ///< ToF PointCloud2 (0 = off)
  double image_rate_hz = 5;     ///< colour CompressedImage (0 = off)
  int jpeg_quality = 80;
  double tf_rate_hz = 30;       ///< /tf and /joint_states at most this often
  double markers_rate_hz = 20;  ///< /persons at most this often
  double diagnostics_rate_hz = 1;
  int max_clients = 8;
  int client_queue_messages = 256;    ///< per client: above this the big channels drop oldest
  int client_queue_kib = 8192;        ///< per client: above this the big channels drop oldest
  int client_hard_limit_kib = 32768;  ///< per client: above this (small messages pile up) it is closed
  int max_incoming_kib = 256;         ///< a bigger client message closes the connection
};

/// Reads the `foxglove:` section (a child Reader; the caller calls finish()).
void read(config::Reader& r, FoxgloveParams& p);

/// Applies --foxglove ADDR:PORT ("PORT" or ":PORT" alone keep the address): enabled, address,
/// port. Throws std::invalid_argument with a one-line reason for anything else.
void apply_listen_flag(const std::string& flag, FoxgloveParams& p);

}  // namespace att::daemon
