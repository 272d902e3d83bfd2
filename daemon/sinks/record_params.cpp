// The `record:` and `replay:` config sections (record_params.hpp); apart from the sink so
// that the config fuzzer (tests/fuzz/fuzz_config.cpp) links without the recorder.
#include "daemon/sinks/record_params.hpp"

#include <cstddef>

namespace att::daemon {

void read(config::Reader& r, RecordParams& p) {
  p.enabled = r.get_bool("enabled", p.enabled,
                         "build the record sink (MCAP recording, socket ops record_start / record_stop); "
                         "--record FILE turns it on too");
  p.path = r.get_string("path", p.path, "record into this MCAP file from the start (\"\" = wait for record_start)");
  p.compression = r.get_string("compression", p.compression, "MCAP chunk compression", {"none", "lz4", "zstd"});
  p.chunk_kb = r.get_int("chunk_kb", p.chunk_kb, 64, 65536, "KiB", "uncompressed size of an MCAP chunk");
  p.zstd_level = r.get_int("zstd_level", p.zstd_level, 1, 19, "", "zstd level (compression: zstd)");
  p.chunk_crc = r.get_bool("chunk_crc", p.chunk_crc,
                           "CRC-32 of each chunk's uncompressed records (false: 0 as rosbag2 writes, a compressed "
                           "chunk carries its codec's checksum instead; the data section CRC is written either way)");
  p.max_file_mb = r.get_double("max_file_mb", p.max_file_mb, 0, 1e7, "MB",
                               "stop writing beyond this file size (the rest is counted as lost); 0 = no limit");
  p.flush_s = r.get_double("flush_s", p.flush_s, 0.05, 60, "s", "the open chunk is written at least this often");
  p.queue_depth = r.get_int("queue_depth", p.queue_depth, 4, 256, "samples",
                            "scans, ToF and colour frames queued per sensor while the record thread waits for a CPU "
                            "(a full queue drops the newest and counts it; colour frames are ~0.9 MB each)");
}

void read(config::Reader& r, ReplayParams& p) {
  static const char* roles[6] = {"laser_low", "laser_high", "tof", "colour", "odometry", "joints"};
  auto t = r.child("topics", "topic replayed into each device by --replay FILE.mcap");
  for (std::size_t i = 0; i < 6; ++i)
    p.topics[i] = t.get_string(roles[i], p.topics[i], std::string("topic for ") + roles[i] + " (\"\" = none)");
  t.finish();
  p.rate = r.get_double("rate", p.rate, 0.01, 100, "", "replay speed (1 = real time)");
}

}  // namespace att::daemon
