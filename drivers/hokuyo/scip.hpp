#pragma once
// SCIP 2.0 wire format (Hokuyo URG-04LX, UTM-30LX, UST-10LX/20LX) as pure functions and a
// byte-stream reply parser. No I/O here.
//
// Framing (sensor -> host), all lines LF-terminated:
//   1. echo of the command line (including any ";string")
//   2. status: 2 chars + 1 checksum char ("00P", "99b" for streamed scans)
//   3. zero or more data lines, each ending with a checksum char
//   4. an empty line, which terminates the reply
// Checksum of a line: ((sum of the bytes before the checksum) & 0x3F) + 0x30.
// Values are 6 bits per char plus 0x30, most significant first: 2-char (12 bit, MS/GS),
// 3-char (18 bit, MD/GD/ME/GE ranges and intensities), 4-char (24 bit, timestamps in ms,
// wrapping every 2^24 ms). Scan data are split into 64-char blocks + checksum per line;
// one value may straddle a line break, so the blocks are concatenated before decoding.
// Ranges below DMIN are error codes, not distances.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace att::drivers::hokuyo {

/// Checksum char of a payload.
char scip_checksum(std::string_view payload);
/// Encode v in n chars (n = 2, 3 or 4); v must fit in 6n bits.
std::string scip_encode(std::uint32_t v, int n);
/// Decode n chars; nullopt if a char is outside 0x30..0x6F.
std::optional<std::uint32_t> scip_decode(std::string_view chars);
/// A payload + its checksum char, as the sensor writes one line (without LF).
std::string scip_line(std::string_view payload);

/// One complete reply: every line without LF, up to (not including) the empty line.
struct ScipReply {
  std::vector<std::string> lines;
  const std::string& echo() const { return lines.at(0); }
  /// Command code of the echo ("MD", "VV", ...), "" if the echo is empty.
  std::string command() const;
};

/// Accumulates bytes from the device into complete replies. Never throws; a line longer
/// than max_line_bytes or with a byte that SCIP never sends (outside printable ASCII; CR
/// is accepted) is garbage: it is dropped with the reply it was in and counted, and the
/// parser resynchronises at the next empty line.
///
/// Allocation: a driver that hands its spent replies back with recycle() (instead of
/// clearing the vector) gets their line buffers reused, so the steady state of a scan
/// stream allocates nothing.
class ScipReplyParser {
 public:
  explicit ScipReplyParser(std::size_t max_line_bytes = 256, std::size_t max_lines = 256);
  /// Feed bytes; completed replies are appended to out.
  void feed(std::string_view bytes, std::vector<ScipReply>& out);
  /// Takes back the line buffers of spent replies and clears the vector.
  void recycle(std::vector<ScipReply>& spent);
  void reset();
  std::uint64_t dropped_lines() const { return dropped_lines_; }

 private:
  void drop_current();  ///< current_'s lines go back to the pool

  std::size_t max_line_bytes_, max_lines_;
  std::string line_;
  ScipReply current_;
  std::vector<std::string> spare_lines_;            ///< cleared, with capacity
  std::vector<std::vector<std::string>> spare_vecs_;  ///< empty, with capacity
  bool overflow_ = false;
  bool resync_ = false;  ///< dropping lines until the next blank line
  std::uint64_t dropped_lines_ = 0;
};

enum class ScipError {
  kNone,
  kTooShort,      ///< reply lacks a status or data line
  kBadStatusSum,  ///< status line checksum mismatch
  kStatus,        ///< status is not success (see ScipStatus::code)
  kBadDataSum,    ///< a data line's checksum mismatch
  kBadChar,       ///< a char outside the encoding's alphabet
  kLength,        ///< data length does not match the requested steps
};
const char* to_string(ScipError e);

/// Status of a reply: its 2-char code and whether its checksum is right.
struct ScipStatus {
  std::string code;
  bool checksum_ok = false;
};
std::optional<ScipStatus> scip_status(const ScipReply& r);

/// Parameters of an MD/ME/GD/GE request, recovered from the echo line.
struct ScanRequest {
  char kind = 'D';      ///< 'D' = ranges (3-char), 'S' = ranges (2-char), 'E' = range+intensity
  int start_step = 0, end_step = 0, cluster = 1;
  int interval = 0;     ///< MD/ME only
  int remaining = 0;    ///< MD/ME only: scans left (0 = unlimited)
  bool streamed = false;  ///< M? rather than G?
  int steps() const { return (end_step - start_step) / (cluster < 1 ? 1 : cluster) + 1; }
};
std::optional<ScanRequest> parse_scan_request(std::string_view echo);
/// "MD0000108001000" etc.
std::string scan_command(char kind, int start_step, int end_step, int cluster, int interval, int count,
                         bool streamed);

/// A decoded scan: sensor timestamp (ms, 24 bit) and per-step values in mm.
struct ScipScan {
  std::uint32_t timestamp_ms = 0;
  std::vector<std::uint32_t> ranges_mm;
  std::vector<std::uint32_t> intensities;  ///< empty unless 'E'
};

/// Decodes a scan reply (MD/MS/ME/GD/GS/GE) into out, reusing its buffers.
/// Streamed scans carry status "99"; single scans (G?) "00".
ScipError decode_scan(const ScipReply& reply, ScipScan& out, ScanRequest* request_out = nullptr);

/// "KEY:VALUE;S" lines of VV/PP/II into a map (checksum with or without ';' accepted,
/// as firmwares differ). Lines with a bad checksum are skipped and counted in *bad.
std::map<std::string, std::string> parse_info(const ScipReply& reply, int* bad = nullptr);

/// PP parameters.
struct SensorParams {
  std::string model;
  int dmin_mm = 20, dmax_mm = 30000, ares = 1440, amin = 0, amax = 1080, afrt = 540, scan_rpm = 2400;
  /// Angle (rad) of step i: (i - AFRT) * 2 pi / ARES.
  double step_angle_rad(int step) const;
};
std::optional<SensorParams> parse_params(const std::map<std::string, std::string>& pp);

/// Unwraps 24-bit millisecond timestamps into a monotonic 64-bit count.
class TimestampUnwrapper {
 public:
  std::int64_t unwrap(std::uint32_t ts_ms);
  void reset() { have_ = false; }

 private:
  bool have_ = false;
  std::uint32_t last_ = 0;
  std::int64_t epoch_ = 0;
};

}  // namespace att::drivers::hokuyo
