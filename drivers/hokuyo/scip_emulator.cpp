#include "drivers/hokuyo/scip_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace att::drivers::hokuyo {

EmulatorModel emulator_model(const std::string& name) {
  EmulatorModel m;
  if (name == "utm30lx" || name.empty()) return m;
  if (name == "ust10lx") {
    m.product = "UST-10LX (attentiond emulator)";
    m.params = {"UST-10LX", 20, 30000, 1440, 0, 1080, 540, 2400};
    return m;
  }
  if (name == "urg04lx") {
    m.product = "URG-04LX (attentiond emulator)";
    m.params = {"URG-04LX", 20, 5600, 1024, 44, 725, 384, 600};
    return m;
  }
  throw std::invalid_argument("unknown scanner model '" + name + "' (utm30lx, ust10lx, urg04lx)");
}

EmulatorFaults parse_faults(const std::string& spec) {
  EmulatorFaults f;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("fault '" + item + "' needs =value");
    const std::string k = item.substr(0, eq);
    const std::string v = item.substr(eq + 1);
    try {
      if (k == "garble") f.garble_probability = std::stod(v);
      else if (k == "checksum") f.checksum_probability = std::stod(v);
      else if (k == "truncate") f.truncate_probability = std::stod(v);
      else if (k == "status") f.status_error_probability = std::stod(v);
      else if (k == "babble") f.babble_probability = std::stod(v);
      else if (k == "stall-after") f.stall_after_scans = std::stol(v);
      else if (k == "drop-after") f.drop_after_scans = std::stol(v);
      else if (k == "seed") f.seed = std::stoull(v);
      else throw std::invalid_argument("unknown fault '" + k + "'");
    } catch (const std::logic_error& e) {
      if (dynamic_cast<const std::invalid_argument*>(&e) && std::string(e.what()).rfind("unknown", 0) == 0) throw;
      throw std::invalid_argument("bad value in fault '" + item + "'");
    }
  }
  return f;
}

ScipEmulator::ScipEmulator(EmulatorModel model, ScanSource source, EmulatorFaults faults)
    : model_(std::move(model)), source_(std::move(source)), faults_(faults), rng_(faults.seed) {}

std::uint32_t ScipEmulator::sensor_ms(double now_s) const {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(now_s * 1000.0 + time_offset_ms) & 0xFFFFFF);
}

std::string ScipEmulator::info_line(const std::string& key, const std::string& value) const {
  const std::string body = key + ":" + value;
  return body + ";" + scip_checksum(body) + "\n";
}

std::string ScipEmulator::on_bytes(std::string_view bytes, double now_s) {
  std::string out;
  for (char c : bytes) {
    if (c == '\n' || c == '\r') {
      if (!pending_.empty()) out += handle(pending_, now_s);
      pending_.clear();
    } else if (pending_.size() < 128) {
      pending_.push_back(c);
    }
  }
  return out;
}

static std::string status_block(const std::string& echo, const std::string& code) {
  return echo + "\n" + scip_line(code) + "\n";
}

std::string ScipEmulator::handle(const std::string& line, double now_s) {
  std::string cmd = line.substr(0, line.find(';'));
  if (cmd.size() > 16 + 2) return status_block(line, "0D") + "\n";
  if (time_adjust_ && cmd.rfind("TM", 0) != 0) return status_block(line, "0E") + "\n";
  const std::string code = cmd.substr(0, 2);
  if (cmd == "SCIP2.0") return status_block(line, "0E") + "\n";  // already in SCIP 2.0
  if (code == "VV") {
    return status_block(line, "00") + info_line("VEND", model_.vendor) + info_line("PROD", model_.product) +
           info_line("FIRM", model_.firmware) + info_line("PROT", "SCIP 2.0") + info_line("SERI", model_.serial) + "\n";
  }
  if (code == "PP") {
    const auto& p = model_.params;
    return status_block(line, "00") + info_line("MODL", p.model) + info_line("DMIN", std::to_string(p.dmin_mm)) +
           info_line("DMAX", std::to_string(p.dmax_mm)) + info_line("ARES", std::to_string(p.ares)) +
           info_line("AMIN", std::to_string(p.amin)) + info_line("AMAX", std::to_string(p.amax)) +
           info_line("AFRT", std::to_string(p.afrt)) + info_line("SCAN", std::to_string(p.scan_rpm)) + "\n";
  }
  if (code == "II") {
    return status_block(line, "00") + info_line("MODL", model_.params.model) +
           info_line("LASR", laser_on_ ? "ON" : "OFF") + info_line("SCSP", std::to_string(model_.params.scan_rpm)) +
           info_line("MESM", stream_.active ? "Measuring" : "Idle") + info_line("SBPS", "Ethernet 100 [Mbps]") +
           info_line("TIME", scip_encode(sensor_ms(now_s), 4)) + info_line("STAT", "Sensor works well.") + "\n";
  }
  if (cmd == "BM") {
    const std::string st = laser_on_ ? "02" : "00";
    laser_on_ = true;
    return status_block(line, st) + "\n";
  }
  if (cmd == "QT") {
    laser_on_ = false;
    stream_.active = false;
    return status_block(line, "00") + "\n";
  }
  if (cmd == "RS" || cmd == "RT") {
    laser_on_ = false;
    stream_.active = false;
    time_adjust_ = false;
    return status_block(line, "00") + "\n";
  }
  if (cmd == "TM0") {
    time_adjust_ = true;
    return status_block(line, "00") + "\n";
  }
  if (cmd == "TM1") {
    if (!time_adjust_) return status_block(line, "01") + "\n";
    return status_block(line, "00") + scip_line(scip_encode(sensor_ms(now_s), 4)) + "\n\n";
  }
  if (cmd == "TM2") {
    time_adjust_ = false;
    return status_block(line, "00") + "\n";
  }
  if ((code[0] == 'G' || code[0] == 'M') && (code[1] == 'D' || code[1] == 'S' || code[1] == 'E')) {
    const auto req = parse_scan_request(cmd);
    if (!req || (req->streamed ? cmd.size() != 15 : cmd.size() != 12)) return status_block(line, "0C") + "\n";
    const auto& p = model_.params;
    if (req->start_step < p.amin || req->start_step > p.amax) return status_block(line, "01") + "\n";
    if (req->end_step > p.amax) return status_block(line, "04") + "\n";
    if (req->cluster > 99) return status_block(line, "03") + "\n";
    if (!req->streamed) {
      if (!laser_on_) return status_block(line, "02") + "\n";
      return scan_reply(line, req->kind, req->start_step, req->end_step, req->cluster, "00", now_s, false);
    }
    laser_on_ = true;  // MD/ME switch the laser on
    stream_.active = true;
    stream_.kind = req->kind;
    stream_.start = req->start_step;
    stream_.end = req->end_step;
    stream_.cluster = req->cluster;
    stream_.interval = req->interval;
    stream_.remaining = req->remaining;
    stream_.unlimited = req->remaining == 0;
    stream_.cmd_prefix = line.substr(0, 13);
    stream_.next_s = now_s + scan_period_s();
    stream_.skip = 0;
    return status_block(line, "00") + "\n";
  }
  return status_block(line, "0E") + "\n";
}

std::string ScipEmulator::scan_reply(const std::string& echo, char kind, int start, int end, int cluster,
                                     const char* status, double now_s, bool inject) {
  const auto& p = model_.params;
  const std::size_t all = static_cast<std::size_t>(p.amax - p.amin + 1);
  ranges_.assign(all, 0);
  intens_.assign(all, 0);
  source_(seq_++, now_s, ranges_, intens_);
  std::uniform_real_distribution<double> u(0, 1);
  const bool status_err = inject && u(rng_) < faults_.status_error_probability;
  std::string out = echo + "\n" + scip_line(status_err ? "50" : status) + "\n";
  if (status_err) return out + "\n";
  out += scip_line(scip_encode(sensor_ms(now_s), 4)) + "\n";
  const int n = kind == 'S' ? 2 : 3;
  std::string data;
  for (int s = start; s <= end; s += cluster) {
    std::uint32_t r = 0xFFFFFFFF, in = 0;  // cluster = min range, max intensity
    for (int k = s; k < s + cluster && k <= end; ++k) {
      const std::size_t i = static_cast<std::size_t>(k - p.amin);
      r = std::min(r, ranges_[i]);
      in = std::max(in, intens_[i]);
    }
    if (kind == 'S' && r > 4095) r = 4095;
    data += scip_encode(r, n);
    if (kind == 'E') data += scip_encode(std::min<std::uint32_t>(in, (1u << 18) - 1), 3);
  }
  const bool garble = inject && u(rng_) < faults_.garble_probability;
  const bool badsum = inject && u(rng_) < faults_.checksum_probability;
  const bool truncate = inject && u(rng_) < faults_.truncate_probability;
  std::vector<std::string> lines;
  for (std::size_t i = 0; i < data.size(); i += 64) lines.push_back(scip_line(std::string_view(data).substr(i, 64)));
  if (garble && !lines.empty()) {
    auto& l = lines[lines.size() / 2];
    l[l.size() / 3] = '~';  // outside the alphabet
  }
  if (badsum && !lines.empty()) {
    auto& l = lines.front();
    l.back() = static_cast<char>(l.back() == '0' ? '1' : '0');
  }
  if (truncate) lines.resize(lines.size() / 2);
  if (status_err || garble || badsum || truncate) fault_out(now_s);
  for (const auto& l : lines) out += l + "\n";
  return out + "\n";
}

std::string ScipEmulator::tick(double now_s) {
  if (!stream_.active || now_s < stream_.next_s) return {};
  stream_.next_s += scan_period_s();
  if (stream_.next_s < now_s) stream_.next_s = now_s + scan_period_s();  // we fell behind: no burst
  if (stream_.skip-- > 0) return {};
  stream_.skip = stream_.interval;
  if (faults_.stall_after_scans >= 0 && static_cast<long>(scans_sent_) >= faults_.stall_after_scans) {
    fault_out(now_s);
    return {};
  }
  if (faults_.drop_after_scans >= 0 && static_cast<long>(scans_sent_) >= faults_.drop_after_scans) {
    disconnect_ = true;
    return {};
  }
  int remaining = 0;
  if (!stream_.unlimited) {
    remaining = --stream_.remaining;
    if (remaining <= 0) stream_.active = false;
  }
  char count[12];
  std::snprintf(count, sizeof count, "%02d", std::clamp(remaining, 0, 99));
  ++scans_sent_;
  if (faults_.babble_probability > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < faults_.babble_probability) {
    // a babbling sensor: about a scan's worth of random bytes, some of them newlines
    std::string junk(3000, '\0');
    for (auto& c : junk) c = static_cast<char>(rng_() & 0xFF);
    for (std::size_t i = 0; i < junk.size(); i += 61) junk[i] = '\n';
    fault_out(now_s);
    return junk;
  }
  return scan_reply(stream_.cmd_prefix + count, stream_.kind, stream_.start, stream_.end, stream_.cluster, "99",
                    now_s, true);
}

}  // namespace att::drivers::hokuyo
