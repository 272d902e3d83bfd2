#pragma once
// hal::LaserScanner for SCIP 2.0 scanners (UTM-30LX, UST-10LX/20LX over TCP; URG-04LX
// over USB serial). Passive: the daemon's driver thread calls read() in a loop.
//
// Connection sequence: QT (stop; also the probe: an 'E' reply means SCIP 1.1 -> send
// "SCIP2.0"; "0Ee" means stuck in time-adjust mode -> send TM2), VV, PP, II, time
// synchronisation (TM0, several TM1 round trips, TM2) and then continuous measurement
// (ME with intensities, or MD). Sensor timestamps (24-bit ms) are unwrapped and mapped
// onto the host's monotonic clock with the offset from the best (shortest round-trip)
// TM1 sample, then kept honest during streaming: a scan can never be stamped after it
// was received, so a negative residual pulls the offset back at once, while a slow
// filter follows drift. A residual over 500 ms is a jump of the sensor clock (reset, glitch):
// the offset is re-anchored at once and health is degraded for 1 s, naming the jump.
//
// Faults: garbled/truncated lines and checksum errors drop that scan (error counter,
// health degraded for a while); status errors restart streaming; a sensor that stops
// streaming for stall_timeout gets the measurement restarted, then a reconnect; a lost
// TCP connection or unplugged USB device is reconnected with exponential back-off.
// read() never blocks longer than its timeout (plus one connection attempt).
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "drivers/hokuyo/byte_stream.hpp"
#include "drivers/hokuyo/scip.hpp"
#include "hal/device.hpp"

namespace att::drivers::hokuyo {

struct HokuyoParams {
  std::string transport = "tcp";  ///< "tcp" or "serial"
  std::string host = "192.168.0.10";
  int port = 10940;
  std::string device = "/dev/ttyACM0";
  int baud = 115200;
  bool intensities = true;   ///< ME (range + intensity) rather than MD
  int start_step = -1;       ///< -1 = AMIN from PP
  int end_step = -1;         ///< -1 = AMAX from PP
  int cluster = 1;
  std::string frame_id = "laser";
  double command_timeout_s = 1.0;
  double stall_timeout_s = 1.0;
  double reconnect_min_s = 0.1;
  double reconnect_max_s = 5.0;
  int time_sync_samples = 5;
};

class HokuyoLaser final : public hal::LaserScanner {
 public:
  /// stream: the transport (make_tcp_stream / make_serial_stream, or a test's).
  HokuyoLaser(HokuyoParams p, std::unique_ptr<ByteStream> stream);
  ~HokuyoLaser() override;

  void configure() override;  ///< connects and handshakes once; throws with the reason if it cannot
  void start() override;
  void stop() override;
  hal::ReadStatus read(hal::LaserScan& out, hal::Duration timeout) override;
  hal::Health health() const override { return health_.get(); }
  hal::DriverCounters counters() const override;
  std::string driver_name() const override { return "hokuyo"; }

  /// Info from the last handshake (VV/PP/II), for status and tests.
  std::map<std::string, std::string> sensor_info() const;
  const SensorParams& sensor_params() const { return params_; }
  /// Estimated host_time - sensor_time (ms) in use.
  double clock_offset_ms() const { return offset_ms_; }

 private:
  bool connect_and_handshake(std::string& err);
  bool command(const std::string& cmd, ScipReply& reply, std::string& err);
  bool sync_time(std::string& err);
  bool start_streaming(std::string& err);
  void drop_connection(const std::string& why);
  hal::Time map_time(std::uint32_t sensor_ms, hal::Time received);
  void fill(const ScipScan& s, const ScanRequest& req, hal::Time stamp, hal::LaserScan& out);

  HokuyoParams p_;
  std::unique_ptr<ByteStream> stream_;
  ScipReplyParser parser_;
  std::vector<ScipReply> replies_;
  std::size_t next_reply_ = 0;
  ScipScan scan_;
  SensorParams params_;
  std::map<std::string, std::string> info_;
  mutable std::mutex info_mutex_;
  hal::HealthCell health_;
  std::atomic<std::uint64_t> samples_{0}, errors_{0}, reconnects_{0};
  std::atomic<bool> running_{false};
  bool streaming_ = false;
  bool restarted_once_ = false;
  hal::Time last_scan_rx_{};
  hal::Time next_connect_{};
  double backoff_s_ = 0;
  TimestampUnwrapper unwrap_;
  double offset_ms_ = 0;
  bool have_offset_ = false;
  double prev_sensor_ms_ = 0;  ///< the previous scan's unwrapped sensor time
  bool have_prev_scan_ = false;
  std::uint64_t seq_ = 0;
  hal::Time degraded_until_{};
};

}  // namespace att::drivers::hokuyo
