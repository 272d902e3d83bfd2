#pragma once
// A SCIP 2.0 sensor emulator (protocol level), used by the `attention-scip-emu` tool and
// by the driver's integration tests. Pure: bytes from the host go in, bytes for the host
// come out; time is passed in. Answers VV, PP, II, BM, QT, RS, RT, TM0/1/2, GD/GS/GE,
// MD/MS/ME (continuous, with remaining-count echo), SCIP2.0; unknown commands get 0E.
//
// Fault injection (all seeded): garble a byte of a scan line, corrupt a checksum,
// truncate a scan, answer with a status error, babble (random bytes instead of a scan),
// stop streaming after N scans, drop the connection after N scans. set_faults() and
// time_offset_ms change them while running (the fault campaign, tools/faults).
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/hokuyo/scip.hpp"

namespace att::drivers::hokuyo {

struct EmulatorModel {
  std::string vendor = "Hokuyo Automatic Co., Ltd.";
  std::string product = "UTM-30LX (attentiond emulator)";
  std::string firmware = "1.20.01";
  std::string serial = "H0000001";
  SensorParams params{"UTM-30LX", 23, 60000, 1440, 0, 1080, 540, 2400};
};
/// "utm30lx" (default), "ust10lx", "urg04lx".
EmulatorModel emulator_model(const std::string& name);

struct EmulatorFaults {
  double garble_probability = 0;    ///< per scan: one data byte replaced by garbage
  double checksum_probability = 0;  ///< per scan: one line's checksum wrong
  double truncate_probability = 0;  ///< per scan: reply cut short (no terminating blank line kept)
  double status_error_probability = 0;  ///< per scan: status "50" (hardware trouble) instead of 99
  double babble_probability = 0;    ///< per scan: random bytes (newlines included) instead of the scan
  long stall_after_scans = -1;      ///< stop streaming silently after this many scans
  long drop_after_scans = -1;       ///< ask for the connection to be closed after this many scans
  std::uint64_t seed = 1;
};
/// Parses "garble=0.01,checksum=0.01,truncate=0.01,status=0.01,babble=0.01,stall-after=100,drop-after=50,seed=3".
EmulatorFaults parse_faults(const std::string& spec);

/// Fills ranges_mm / intensities for steps [amin, amax] of scan number seq at time t_s.
using ScanSource = std::function<void(std::uint64_t seq, double t_s, std::vector<std::uint32_t>& ranges_mm,
                                      std::vector<std::uint32_t>& intensities)>;

class ScipEmulator {
 public:
  ScipEmulator(EmulatorModel model, ScanSource source, EmulatorFaults faults = {});

  /// Host bytes in (any fragmentation); returns reply bytes. now_s: emulator clock.
  std::string on_bytes(std::string_view bytes, double now_s);
  /// Returns the bytes of a streamed scan if one is due at now_s (else "").
  std::string tick(double now_s);
  /// True once a fault asked for the connection to be dropped.
  bool wants_disconnect() const { return disconnect_; }
  /// Period between scans (s), from the model's rpm.
  double scan_period_s() const { return 60.0 / model_.params.scan_rpm; }
  bool streaming() const { return stream_.active; }
  /// Replaces the fault settings (the random stream goes on); stall/drop counts are
  /// compared with the scans sent so far (stall_after_scans = 0 stalls at once).
  void set_faults(const EmulatorFaults& f) {
    faults_ = f;
    fault_pending_ = true;
    fault_output_s_ = 0;
  }
  const EmulatorFaults& faults() const { return faults_; }
  /// Emulator time (s) of the first output shaped by a fault after the last set_faults():
  /// the first babble, garbled / cut / status-error scan, or the first scan withheld by a
  /// stall; 0 until then. The fault campaign measures detection from here.
  double fault_output_s() const { return fault_output_s_; }
  std::uint64_t scans_sent() const { return scans_sent_; }
  /// Sensor time in ms (24-bit wrap) at emulator time now_s; offset for tests.
  std::uint32_t sensor_ms(double now_s) const;
  double time_offset_ms = 123456.0;

 private:
  std::string handle(const std::string& line, double now_s);
  std::string scan_reply(const std::string& echo, char kind, int start, int end, int cluster, const char* status,
                         double now_s, bool inject);
  std::string info_line(const std::string& key, const std::string& value) const;

  EmulatorModel model_;
  ScanSource source_;
  EmulatorFaults faults_;
  bool fault_pending_ = false;
  double fault_output_s_ = 0;
  void fault_out(double now_s) {
    if (fault_pending_) fault_output_s_ = now_s;
    fault_pending_ = false;
  }
  std::mt19937_64 rng_;
  std::string pending_;
  bool laser_on_ = false;
  bool time_adjust_ = false;
  struct Stream {
    bool active = false;
    char kind = 'D';
    int start = 0, end = 0, cluster = 1, interval = 0, remaining = 0;
    bool unlimited = true;
    std::string cmd_prefix;  // echo without the count
    double next_s = 0;
    int skip = 0;
  } stream_;
  std::uint64_t scans_sent_ = 0;
  std::uint64_t seq_ = 0;
  bool disconnect_ = false;
  std::vector<std::uint32_t> ranges_, intens_;
};

}  // namespace att::drivers::hokuyo
