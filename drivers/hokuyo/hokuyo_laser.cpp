#include "drivers/hokuyo/hokuyo_laser.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace att::drivers::hokuyo {
namespace {
using std::chrono::milliseconds;
using hal::Clock;
/// A residual (receive time - mapped sensor time) beyond this is a jump of the sensor clock.
constexpr double kClockJumpMs = 500.0;

milliseconds ms(double s) { return milliseconds(static_cast<long>(s * 1000.0)); }
double ms_between(hal::Time a, hal::Time b) { return std::chrono::duration<double, std::milli>(b - a).count(); }
}  // namespace

HokuyoLaser::HokuyoLaser(HokuyoParams p, std::unique_ptr<ByteStream> stream)
    : p_(std::move(p)), stream_(std::move(stream)), parser_(512, 256) {
  replies_.reserve(8);
  health_.set(hal::HealthState::kFailed, "not connected");
}

HokuyoLaser::~HokuyoLaser() {
  if (stream_ && stream_->is_open()) {
    stream_->write_all("QT\n");
    stream_->close();
  }
}

hal::DriverCounters HokuyoLaser::counters() const {
  return {samples_.load(), errors_.load(), reconnects_.load()};
}

std::map<std::string, std::string> HokuyoLaser::sensor_info() const {
  std::lock_guard<std::mutex> l(info_mutex_);
  return info_;
}

void HokuyoLaser::configure() {
  std::string err;
  if (!connect_and_handshake(err)) {
    health_.set(hal::HealthState::kFailed, err);
    throw std::runtime_error("hokuyo " + stream_->describe() + ": " + err);
  }
}

void HokuyoLaser::start() {
  running_ = true;
  std::string err;
  if (!stream_->is_open() && !connect_and_handshake(err)) {
    health_.set(hal::HealthState::kFailed, err);
    return;  // read() keeps trying with back-off
  }
  if (!start_streaming(err)) drop_connection(err);
}

void HokuyoLaser::stop() {
  running_ = false;
  if (stream_->is_open()) stream_->write_all("QT\n");
  streaming_ = false;
}

bool HokuyoLaser::command(const std::string& cmd, ScipReply& reply, std::string& err) {
  if (!stream_->write_all(cmd + "\n")) {
    err = "write failed (" + cmd + ")";
    return false;
  }
  const auto deadline = Clock::now() + ms(p_.command_timeout_s);
  char buf[4096];
  while (Clock::now() < deadline) {
    for (; next_reply_ < replies_.size(); ++next_reply_) {
      ScipReply& r = replies_[next_reply_];
      // Status 99 is a scan frame of a measurement already running, never the answer to
      // a command: an MD's frames echo the MD itself, and one sent before a QT can still
      // arrive after it, while the driver waits for the next MD's "00".
      const bool scan_frame = r.lines.size() >= 2 && r.lines[1].compare(0, 2, "99") == 0;
      if (!r.lines.empty() && r.lines[0] == cmd && !scan_frame) {
        reply = std::move(r);
        ++next_reply_;
        return true;
      }
    }
    parser_.recycle(replies_);
    next_reply_ = 0;
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
    const long n = stream_->read_some(buf, sizeof buf, std::max(left, milliseconds(1)));
    if (n < 0) {
      err = "connection lost during " + cmd;
      return false;
    }
    parser_.feed(std::string_view(buf, static_cast<std::size_t>(n)), replies_);
  }
  err = "no reply to " + cmd + " within " + std::to_string(p_.command_timeout_s) + " s";
  return false;
}

bool HokuyoLaser::sync_time(std::string& err) {
  ScipReply r;
  if (!command("TM0", r, err)) return false;
  double best_rtt = std::numeric_limits<double>::infinity();
  for (int i = 0; i < p_.time_sync_samples; ++i) {
    const hal::Time t0 = Clock::now();
    if (!command("TM1", r, err)) return false;
    const hal::Time t1 = Clock::now();
    if (r.lines.size() < 3 || r.lines[2].size() != 5 ||
        scip_checksum(std::string_view(r.lines[2]).substr(0, 4)) != r.lines[2][4]) {
      continue;
    }
    const auto ts = scip_decode(std::string_view(r.lines[2]).substr(0, 4));
    if (!ts) continue;
    const double rtt = ms_between(t0, t1);
    if (rtt < best_rtt) {
      best_rtt = rtt;
      const double mid_ms = std::chrono::duration<double, std::milli>((t0 + (t1 - t0) / 2).time_since_epoch()).count();
      unwrap_.reset();
      offset_ms_ = mid_ms - static_cast<double>(unwrap_.unwrap(*ts));
      have_offset_ = true;
    }
  }
  if (!command("TM2", r, err)) return false;
  unwrap_.reset();
  have_prev_scan_ = false;
  return true;
}

bool HokuyoLaser::connect_and_handshake(std::string& err) {
  stream_->close();
  streaming_ = false;
  if (!stream_->open(err)) return false;
  parser_.reset();
  replies_.clear();
  next_reply_ = 0;
  ScipReply r;
  if (!command("QT", r, err)) return false;
  if (auto st = scip_status(r); st && st->code == "0E") {  // stuck in time-adjust mode
    command("TM2", r, err);
  } else if (r.lines.size() >= 2 && r.lines[1] == "E") {  // SCIP 1.1: switch
    if (!command("SCIP2.0", r, err)) return false;
  }
  std::map<std::string, std::string> info;
  for (const char* c : {"VV", "PP", "II"}) {
    if (!command(c, r, err)) return false;
    int bad = 0;
    auto m = parse_info(r, &bad);
    if (bad) errors_ += static_cast<std::uint64_t>(bad);
    info.insert(m.begin(), m.end());
    if (std::string(c) == "PP") {
      auto pp = parse_params(m);
      if (!pp) {
        err = "PP reply lacks DMIN/DMAX/ARES/AMIN/AMAX/AFRT/SCAN";
        return false;
      }
      params_ = *pp;
    }
  }
  {
    std::lock_guard<std::mutex> l(info_mutex_);
    info_ = std::move(info);
  }
  if (!sync_time(err)) return false;
  health_.set(hal::HealthState::kOk);
  return true;
}

bool HokuyoLaser::start_streaming(std::string& err) {
  const int start = p_.start_step >= 0 ? p_.start_step : params_.amin;
  const int end = p_.end_step >= 0 ? p_.end_step : params_.amax;
  if (start < params_.amin || end > params_.amax || end < start) {
    err = "scan steps " + std::to_string(start) + ".." + std::to_string(end) + " outside the sensor's " +
          std::to_string(params_.amin) + ".." + std::to_string(params_.amax);
    return false;
  }
  const std::string cmd = scan_command(p_.intensities ? 'E' : 'D', start, end, p_.cluster, 0, 0, true);
  ScipReply r;
  if (!command(cmd, r, err)) return false;
  const auto st = scip_status(r);
  if (!st || !st->checksum_ok || st->code != "00") {
    err = cmd + " refused with status " + (st ? st->code : std::string("?"));
    return false;
  }
  streaming_ = true;
  last_scan_rx_ = Clock::now();
  return true;
}

void HokuyoLaser::drop_connection(const std::string& why) {
  stream_->close();
  streaming_ = false;
  backoff_s_ = backoff_s_ <= 0 ? p_.reconnect_min_s : std::min(backoff_s_ * 2, p_.reconnect_max_s);
  next_connect_ = Clock::now() + ms(backoff_s_);
  health_.set(hal::HealthState::kFailed, why + "; reconnecting in " + std::to_string(backoff_s_).substr(0, 4) + " s");
}

hal::Time HokuyoLaser::map_time(std::uint32_t sensor_ms, hal::Time received) {
  const double sensor = static_cast<double>(unwrap_.unwrap(sensor_ms));
  const double rx_ms = std::chrono::duration<double, std::milli>(received.time_since_epoch()).count();
  if (!have_offset_) {
    offset_ms_ = rx_ms - sensor;
    have_offset_ = true;
  }
  const double residual = rx_ms - (sensor + offset_ms_);  // >= 0 if the offset is right
  // A scan that arrives late (residual > 0) is a late delivery -- the host or the link was
  // slow, its stamp is still when it was taken -- unless the sensor's own clock went back
  // against the scan before it. (Read as a jump, one scan delayed 0.8 s on a loaded
  // machine re-anchored the clock 0.8 s late and the driver called itself degraded.)
  // Arriving before it was taken (residual < 0) by this much can only be a jump ahead.
  const bool went_back = have_prev_scan_ && sensor - prev_sensor_ms_ < -kClockJumpMs;
  prev_sensor_ms_ = sensor;
  have_prev_scan_ = true;
  if (residual < -kClockJumpMs || (residual > kClockJumpMs && went_back)) {
    // the sensor clock jumped (reset, or a glitch): far more than any transfer delay or
    // drift; re-anchor at once instead of following slowly with stamps seconds off
    offset_ms_ = rx_ms - sensor;
    ++errors_;
    degraded_until_ = received + std::chrono::seconds(1);
    health_.set(hal::HealthState::kDegraded, "sensor clock jumped " + std::string(residual > 0 ? "back" : "ahead") +
                                                 " by " + std::to_string(static_cast<long>(std::abs(residual))) +
                                                 " ms; re-anchored");
  } else if (residual < 0) {
    offset_ms_ += residual;  // a scan cannot arrive before it was taken
  } else {
    offset_ms_ += 0.002 * residual;  // slow drift following
  }
  return hal::Time(std::chrono::duration_cast<hal::Duration>(std::chrono::duration<double, std::milli>(sensor + offset_ms_)));
}

void HokuyoLaser::fill(const ScipScan& s, const ScanRequest& req, hal::Time stamp, hal::LaserScan& out) {
  out.header.stamp = stamp;
  out.header.frame_id = p_.frame_id;
  out.header.seq = seq_++;
  const double step_rad = 2.0 * M_PI / params_.ares;
  out.angle_min_rad = static_cast<float>(params_.step_angle_rad(req.start_step) + step_rad * (req.cluster - 1) / 2.0);
  out.angle_increment_rad = static_cast<float>(step_rad * req.cluster);
  out.range_min_m = static_cast<float>(params_.dmin_mm) / 1000.f;
  out.range_max_m = static_cast<float>(params_.dmax_mm) / 1000.f;
  out.time_increment_s = static_cast<float>(60.0 / params_.scan_rpm / params_.ares);
  const std::size_t n = s.ranges_mm.size();
  out.ranges_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t mm = s.ranges_mm[i];
    // values below DMIN are error codes (no echo, too close, ...): no return
    out.ranges_m[i] = (mm < static_cast<std::uint32_t>(params_.dmin_mm) || mm > static_cast<std::uint32_t>(params_.dmax_mm))
                          ? std::numeric_limits<float>::infinity()
                          : static_cast<float>(mm) / 1000.f;
  }
  out.intensities.resize(s.intensities.size());
  for (std::size_t i = 0; i < s.intensities.size(); ++i) out.intensities[i] = static_cast<float>(s.intensities[i]);
}

hal::ReadStatus HokuyoLaser::read(hal::LaserScan& out, hal::Duration timeout) {
  const auto deadline = Clock::now() + timeout;
  std::string err;
  if (!stream_->is_open() || !streaming_) {
    if (Clock::now() < next_connect_) {
      std::this_thread::sleep_until(std::min(deadline, next_connect_));
      return hal::ReadStatus::kTimeout;
    }
    ++reconnects_;
    if (!connect_and_handshake(err) || !start_streaming(err)) {
      drop_connection(err);
      return hal::ReadStatus::kError;
    }
    backoff_s_ = 0;
  }
  char buf[8192];
  int late_reads = 0;
  while (true) {
    for (; next_reply_ < replies_.size(); ++next_reply_) {
      const ScipReply& r = replies_[next_reply_];
      const std::string cmd = r.command();
      if (cmd != "MD" && cmd != "ME" && cmd != "MS") continue;  // late replies to other commands
      ScanRequest req;
      const ScipError e = decode_scan(r, scan_, &req);
      if (e == ScipError::kStatus) {
        const auto st = scip_status(r);
        if (st && st->code == "00") continue;  // acknowledgement of the ME command itself
        ++errors_;
        health_.set(hal::HealthState::kDegraded, "sensor status " + (st ? st->code : std::string("?")) + "; restarting measurement");
        ++next_reply_;
        stream_->write_all("QT\n");
        streaming_ = false;
        return hal::ReadStatus::kError;
      }
      if (e != ScipError::kNone) {
        ++errors_;
        degraded_until_ = Clock::now() + std::chrono::seconds(1);
        health_.set(hal::HealthState::kDegraded, std::string("scan dropped: ") + to_string(e));
        // No sample this time: return at once, so the caller sees the degraded health now
        // rather than when its read times out.
        ++next_reply_;
        return hal::ReadStatus::kTimeout;
      }
      ++next_reply_;
      const hal::Time rx = Clock::now();
      fill(scan_, req, map_time(scan_.timestamp_ms, rx), out);
      last_scan_rx_ = rx;
      restarted_once_ = false;
      if (rx >= degraded_until_) health_.set(hal::HealthState::kOk);  // 1 s without faults clears "degraded"
      ++samples_;
      return hal::ReadStatus::kOk;
    }
    parser_.recycle(replies_);  // their line buffers are reused: no allocation per scan
    next_reply_ = 0;
    const hal::Time now = Clock::now();
    if (ms_between(last_scan_rx_, now) > p_.stall_timeout_s * 1000.0) {
      ++errors_;
      if (!restarted_once_) {
        restarted_once_ = true;
        health_.set(hal::HealthState::kDegraded, "sensor stopped streaming; restarting measurement");
        stream_->write_all("QT\n");
        streaming_ = false;
        if (!start_streaming(err)) {
          drop_connection("sensor stopped streaming and did not restart: " + err);
          return hal::ReadStatus::kError;
        }
      } else {
        drop_connection("sensor stopped streaming");
        return hal::ReadStatus::kError;
      }
    }
    // At the deadline, take what has arrived without waiting before saying "no scan": a
    // thread that runs late (a loaded machine) must not report a scan that is already in
    // the socket as missing. Bounded, so a babbling sensor cannot keep read() here.
    const bool late = now >= deadline;
    if (late && ++late_reads > 4) return hal::ReadStatus::kTimeout;
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - now);
    const long n =
        stream_->read_some(buf, sizeof buf, late ? milliseconds(0) : std::clamp(left, milliseconds(1), milliseconds(100)));
    if (n < 0) {
      drop_connection("connection lost (" + stream_->describe() + ")");
      return hal::ReadStatus::kError;
    }
    if (n > 0) {
      const std::uint64_t dropped = parser_.dropped_lines();
      parser_.feed(std::string_view(buf, static_cast<std::size_t>(n)), replies_);
      if (parser_.dropped_lines() != dropped && next_reply_ >= replies_.size()) {
        // bytes that are no SCIP (a babbling sensor, a wrong baud rate): say so now, as
        // for a dropped scan, rather than when the scans have been missing long enough
        ++errors_;
        degraded_until_ = Clock::now() + std::chrono::seconds(1);
        health_.set(hal::HealthState::kDegraded, "garbage from the sensor: " +
                                                     std::to_string(parser_.dropped_lines() - dropped) +
                                                     " lines that are not SCIP dropped");
        return hal::ReadStatus::kTimeout;
      }
    }
    if ((!running_ || late) && n == 0) return hal::ReadStatus::kTimeout;
  }
}

}  // namespace att::drivers::hokuyo
