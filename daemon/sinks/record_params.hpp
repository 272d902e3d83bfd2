#pragma once
// Config of MCAP recording (`record:`) and of `--replay FILE.mcap` (`replay:`); read by
// daemon/settings.cpp, used by daemon/sinks/record.cpp (docs/recording.md, docs/config.md).
#include <array>
#include <string>

#include "config/src/reader.hpp"

namespace att::daemon {

struct RecordParams {
  bool enabled = false;           ///< the record sink exists (socket ops record_start / record_stop)
  std::string path;               ///< record from the start into this file ("" = wait for record_start)
  std::string compression = "zstd";  ///< chunk compression: none, lz4, zstd (bench_record: zstd 1 is smaller than lz4 at the same CPU)
  int chunk_kb = 4096;            ///< uncompressed chunk size
  int zstd_level = 1;
  bool chunk_crc = false;         ///< CRC-32 of each chunk's records (else the codec's checksum; mcap::WriterOptions)
  double max_file_mb = 0;         ///< stop writing (and count the drops) beyond this size; 0 = no limit
  double flush_s = 1.0;           ///< the open chunk goes to disk at least this often
  int queue_depth = 16;           ///< samples per sensor queued for the record thread (0.4 s of scans at 40 Hz)
};

/// Topic per device role (drivers/registry.hpp kDeviceRoles order), as recorded by the
/// record sink; `replay.topics.<role>` maps them for files from other recorders.
inline constexpr std::array<const char*, 6> kDefaultTopics{"/scan_low", "/scan_high", "/tof/points",
                                                           "/camera/image_raw", "/odom", "/joint_states"};

struct ReplayParams {
  std::array<std::string, 6> topics{kDefaultTopics[0], kDefaultTopics[1], kDefaultTopics[2],
                                    kDefaultTopics[3], kDefaultTopics[4], kDefaultTopics[5]};
  double rate = 1.0;  ///< 1 = real time, 2 = twice as fast
};

void read(config::Reader& r, RecordParams& p);
void read(config::Reader& r, ReplayParams& p);

}  // namespace att::daemon
