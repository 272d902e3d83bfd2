#include "drivers/hokuyo/scip.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace att::drivers::hokuyo {

char scip_checksum(std::string_view payload) {
  unsigned sum = 0;
  for (unsigned char c : payload) sum += c;
  return static_cast<char>((sum & 0x3F) + 0x30);
}

std::string scip_encode(std::uint32_t v, int n) {
  std::string s(static_cast<std::size_t>(n), '0');
  for (int i = n - 1; i >= 0; --i) {
    s[static_cast<std::size_t>(i)] = static_cast<char>((v & 0x3F) + 0x30);
    v >>= 6;
  }
  return s;
}

std::optional<std::uint32_t> scip_decode(std::string_view chars) {
  std::uint32_t v = 0;
  for (unsigned char c : chars) {
    if (c < 0x30 || c > 0x6F) return std::nullopt;
    v = (v << 6) | (c - 0x30u);
  }
  return v;
}

std::string scip_line(std::string_view payload) {
  std::string s(payload);
  s.push_back(scip_checksum(payload));
  return s;
}

std::string ScipReply::command() const {
  if (lines.empty() || lines[0].size() < 2) return {};
  return lines[0].substr(0, 2);
}

ScipReplyParser::ScipReplyParser(std::size_t max_line_bytes, std::size_t max_lines)
    : max_line_bytes_(max_line_bytes), max_lines_(max_lines) {
  line_.reserve(max_line_bytes);
}

void ScipReplyParser::reset() {
  line_.clear();
  drop_current();
  overflow_ = false;
  resync_ = false;
}

namespace {
/// SCIP 2.0 replies are printable ASCII (0x20-0x7E) with LF line ends; CR is accepted.
bool printable_byte(unsigned char u) { return (u >= 0x20 && u <= 0x7E) || u == '\r'; }

bool printable(std::string_view part) {
  // 8 bytes at a time: a word with no byte < 0x20, none >= 0x80 and none == 0x7F is all
  // printable; any other word (a CR, or garbage) is looked at byte by byte
  constexpr std::uint64_t ones = 0x0101010101010101ull, high = 0x8080808080808080ull;
  const auto has_less = [](std::uint64_t x, std::uint64_t n) { return (x - ones * n) & ~x & high; };
  std::size_t i = 0;
  for (; i + 8 <= part.size(); i += 8) {
    std::uint64_t w;
    std::memcpy(&w, part.data() + i, 8);
    if (((w & high) | has_less(w, 0x20) | has_less(w ^ (ones * 0x7F), 1)) == 0) continue;
    for (std::size_t k = i; k < i + 8; ++k) {
      if (!printable_byte(static_cast<unsigned char>(part[k]))) return false;
    }
  }
  for (; i < part.size(); ++i) {
    if (!printable_byte(static_cast<unsigned char>(part[i]))) return false;
  }
  return true;
}
}  // namespace

void ScipReplyParser::feed(std::string_view bytes, std::vector<ScipReply>& out) {
  // Whole runs up to the next LF are appended at once (memchr), not byte by byte.
  while (!bytes.empty()) {
    const void* lf = std::memchr(bytes.data(), '\n', bytes.size());
    const std::size_t run = lf ? static_cast<std::size_t>(static_cast<const char*>(lf) - bytes.data()) : bytes.size();
    const std::string_view part = bytes.substr(0, run);
    if (overflow_) {
      // garbage: dropped until the line ends
    } else if (!printable(part)) {
      overflow_ = true;  // a byte no SCIP reply has (control or 8-bit): garbage, dropped with its line
    } else if (part.find('\r') == std::string_view::npos) {
      if (line_.size() + part.size() > max_line_bytes_) overflow_ = true;
      else line_.append(part);
    } else {
      for (char c : part) {
        if (c == '\r') continue;  // CRLF is accepted
        if (line_.size() >= max_line_bytes_) {
          overflow_ = true;  // garbage: drop until the line ends
          break;
        }
        line_.push_back(c);
      }
    }
    bytes.remove_prefix(lf ? run + 1 : run);
    if (!lf) break;
    if (overflow_) {
      ++dropped_lines_;
      overflow_ = false;
      line_.clear();
      drop_current();  // the reply it belonged to is lost; resync at the blank line
      resync_ = true;
      continue;
    }
    if (resync_) {
      if (line_.empty()) resync_ = false;
      line_.clear();
      continue;
    }
    if (line_.empty()) {
      if (!current_.lines.empty()) {
        out.emplace_back();
        out.back().lines.swap(current_.lines);
        if (!spare_vecs_.empty()) {
          current_.lines.swap(spare_vecs_.back());
          spare_vecs_.pop_back();
        }
      }
      continue;
    }
    if (current_.lines.size() >= max_lines_) {
      ++dropped_lines_;
      drop_current();
    }
    if (spare_lines_.empty()) {
      current_.lines.push_back(line_);
    } else {
      current_.lines.push_back(std::move(spare_lines_.back()));
      spare_lines_.pop_back();
      current_.lines.back().assign(line_);
    }
    line_.clear();
  }
}

void ScipReplyParser::drop_current() {
  for (auto& l : current_.lines) {
    l.clear();
    spare_lines_.push_back(std::move(l));
  }
  current_.lines.clear();
}

void ScipReplyParser::recycle(std::vector<ScipReply>& spent) {
  for (auto& r : spent) {
    for (auto& l : r.lines) {
      l.clear();
      spare_lines_.push_back(std::move(l));
    }
    r.lines.clear();
    spare_vecs_.push_back(std::move(r.lines));
  }
  spent.clear();
}

const char* to_string(ScipError e) {
  switch (e) {
    case ScipError::kNone: return "ok";
    case ScipError::kTooShort: return "reply too short";
    case ScipError::kBadStatusSum: return "status checksum error";
    case ScipError::kStatus: return "status error";
    case ScipError::kBadDataSum: return "data checksum error";
    case ScipError::kBadChar: return "invalid character";
    case ScipError::kLength: return "data length mismatch";
  }
  return "?";
}

std::optional<ScipStatus> scip_status(const ScipReply& r) {
  if (r.lines.size() < 2) return std::nullopt;
  const std::string& s = r.lines[1];
  if (s.size() == 3) return ScipStatus{s.substr(0, 2), scip_checksum(s.substr(0, 2)) == s[2]};
  // SCIP 1.1 style single-char status, or garbage
  return ScipStatus{s.substr(0, s.size() < 2 ? s.size() : 2), false};
}

static bool digits(std::string_view s, int& out) {
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return !s.empty();
}

std::optional<ScanRequest> parse_scan_request(std::string_view echo) {
  if (echo.size() < 12) return std::nullopt;
  ScanRequest r;
  if (echo[0] == 'M') r.streamed = true;
  else if (echo[0] != 'G') return std::nullopt;
  r.kind = echo[1];
  if (r.kind != 'D' && r.kind != 'S' && r.kind != 'E') return std::nullopt;
  if (!digits(echo.substr(2, 4), r.start_step) || !digits(echo.substr(6, 4), r.end_step) ||
      !digits(echo.substr(10, 2), r.cluster)) {
    return std::nullopt;
  }
  if (r.cluster == 0) r.cluster = 1;
  if (r.streamed) {
    if (echo.size() < 15 || !digits(echo.substr(12, 1), r.interval) || !digits(echo.substr(13, 2), r.remaining)) {
      return std::nullopt;
    }
  }
  if (r.end_step < r.start_step) return std::nullopt;
  return r;
}

std::string scan_command(char kind, int start_step, int end_step, int cluster, int interval, int count,
                         bool streamed) {
  char buf[32];
  if (streamed) {
    std::snprintf(buf, sizeof buf, "M%c%04d%04d%02d%01d%02d", kind, start_step, end_step, cluster, interval, count);
  } else {
    std::snprintf(buf, sizeof buf, "G%c%04d%04d%02d", kind, start_step, end_step, cluster);
  }
  return buf;
}

ScipError decode_scan(const ScipReply& reply, ScipScan& out, ScanRequest* request_out) {
  if (reply.lines.size() < 3) return ScipError::kTooShort;
  const auto req = parse_scan_request(reply.lines[0]);
  if (!req) return ScipError::kTooShort;
  if (request_out) *request_out = *req;
  const auto st = scip_status(reply);
  if (!st || !st->checksum_ok) return ScipError::kBadStatusSum;
  if (st->code != "99" && st->code != "00") return ScipError::kStatus;
  const std::string& ts = reply.lines[2];
  if (ts.size() != 5 || scip_checksum(std::string_view(ts).substr(0, 4)) != ts[4]) return ScipError::kBadDataSum;
  const auto t = scip_decode(std::string_view(ts).substr(0, 4));
  if (!t) return ScipError::kBadChar;
  out.timestamp_ms = *t;

  const int per_value = req->kind == 'S' ? 2 : 3;
  const int values_per_step = req->kind == 'E' ? 2 : 1;
  const std::size_t steps = static_cast<std::size_t>(req->steps());
  const std::size_t need = steps * static_cast<std::size_t>(per_value * values_per_step);
  out.ranges_mm.resize(steps);
  out.intensities.resize(req->kind == 'E' ? steps : 0);

  // Decode straight from the lines, carrying a partial value across line breaks.
  std::uint32_t acc = 0;
  int acc_chars = 0;
  std::size_t value_index = 0, total = 0;
  for (std::size_t li = 3; li < reply.lines.size(); ++li) {
    const std::string& l = reply.lines[li];
    if (l.size() < 2) return ScipError::kLength;
    const std::size_t n = l.size() - 1;
    unsigned sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned char c = static_cast<unsigned char>(l[i]);
      sum += c;
      if (c < 0x30 || c > 0x6F) return ScipError::kBadChar;
      acc = (acc << 6) | (c - 0x30u);
      if (++acc_chars == per_value) {
        if (value_index >= steps * values_per_step) return ScipError::kLength;
        const std::size_t step = value_index / values_per_step;
        if (values_per_step == 2 && (value_index & 1)) out.intensities[step] = acc;
        else out.ranges_mm[step] = acc;
        ++value_index;
        acc = 0;
        acc_chars = 0;
      }
    }
    if (static_cast<char>((sum & 0x3F) + 0x30) != l[n]) return ScipError::kBadDataSum;
    total += n;
  }
  if (total != need) return ScipError::kLength;
  return ScipError::kNone;
}

std::map<std::string, std::string> parse_info(const ScipReply& reply, int* bad) {
  std::map<std::string, std::string> m;
  int nbad = 0;
  for (std::size_t i = 2; i < reply.lines.size(); ++i) {
    const std::string& l = reply.lines[i];
    // KEY:VALUE;S — the ';' is always the second-last char (the checksum may itself be ';')
    const auto colon = l.find(':');
    const std::size_t semi = l.size() >= 2 ? l.size() - 2 : std::string::npos;
    if (colon == std::string::npos || semi == std::string::npos || l[semi] != ';' || semi < colon) {
      ++nbad;
      continue;
    }
    const char sum = l.back();
    const std::string_view body(l.data(), semi);
    const std::string_view body_semi(l.data(), semi + 1);
    if (scip_checksum(body) != sum && scip_checksum(body_semi) != sum) {
      ++nbad;
      continue;
    }
    m[l.substr(0, colon)] = l.substr(colon + 1, semi - colon - 1);
  }
  if (bad) *bad = nbad;
  return m;
}

double SensorParams::step_angle_rad(int step) const {
  return static_cast<double>(step - afrt) * 2.0 * M_PI / static_cast<double>(ares);
}

std::optional<SensorParams> parse_params(const std::map<std::string, std::string>& pp) {
  SensorParams p;
  auto num = [&](const char* k, int& v) {
    auto it = pp.find(k);
    if (it == pp.end()) return false;
    int x = 0;
    std::size_t i = 0;
    while (i < it->second.size() && it->second[i] >= '0' && it->second[i] <= '9') {
      if (x > 99999999) return false;  // no sensor parameter has 10 digits: garbage (and int overflow)
      x = x * 10 + (it->second[i++] - '0');
    }
    if (i == 0) return false;
    v = x;
    return true;
  };
  if (!num("DMIN", p.dmin_mm) || !num("DMAX", p.dmax_mm) || !num("ARES", p.ares) || !num("AMIN", p.amin) ||
      !num("AMAX", p.amax) || !num("AFRT", p.afrt) || !num("SCAN", p.scan_rpm)) {
    return std::nullopt;
  }
  if (p.ares <= 0 || p.amax < p.amin) return std::nullopt;
  if (auto it = pp.find("MODL"); it != pp.end()) p.model = it->second;
  return p;
}

std::int64_t TimestampUnwrapper::unwrap(std::uint32_t ts) {
  constexpr std::int64_t kWrap = std::int64_t{1} << 24;
  ts &= 0xFFFFFF;
  if (have_ && ts < last_ && (last_ - ts) > (kWrap / 2)) epoch_ += kWrap;
  have_ = true;
  last_ = ts;
  return epoch_ + ts;
}

}  // namespace att::drivers::hokuyo
