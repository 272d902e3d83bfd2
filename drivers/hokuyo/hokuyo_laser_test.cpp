// The real driver against the SCIP emulator over TCP loopback and over a pty.
#include "drivers/hokuyo/hokuyo_laser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <thread>

#include "drivers/hokuyo/emulator_server.hpp"

using namespace att::drivers::hokuyo;
using namespace std::chrono_literals;

namespace {
// A room: 3 m everywhere, one "pole" at 1.5 m around step 540 (straight ahead).
void room(std::uint64_t, double, std::vector<std::uint32_t>& r, std::vector<std::uint32_t>& in) {
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i] = (i >= 530 && i <= 550) ? 1500 : 3000;
    in[i] = 1000;
  }
  r[10] = 1;  // an error code (below DMIN): must come out as "no return"
}

EmulatorServer::Factory factory(EmulatorFaults f = {}) {
  return [f] { return std::make_unique<ScipEmulator>(emulator_model("utm30lx"), room, f); };
}

HokuyoParams fast_params() {
  HokuyoParams p;
  p.stall_timeout_s = 0.3;
  p.reconnect_min_s = 0.05;
  p.reconnect_max_s = 0.2;
  p.command_timeout_s = 2.0;  // a reply that never comes costs this; a loaded machine can take 0.5 s
  return p;
}

int read_n(HokuyoLaser& l, int n, att::hal::LaserScan& s, std::chrono::seconds budget = 5s) {
  int ok = 0;
  const auto end = std::chrono::steady_clock::now() + budget;
  while (ok < n && std::chrono::steady_clock::now() < end) {
    if (l.read(s, 200ms) == att::hal::ReadStatus::kOk) ++ok;
  }
  return ok;
}

// An emulated sensor with the given faults on loopback TCP and the driver connected,
// configured and streaming from it.
struct Rig {
  explicit Rig(EmulatorFaults f) : server(factory(f)) {
    server.start_tcp();
    laser = std::make_unique<HokuyoLaser>(fast_params(), make_tcp_stream("127.0.0.1", server.port()));
    laser->configure();
    laser->start();
  }
  EmulatorServer server;
  std::unique_ptr<HokuyoLaser> laser;
};
}  // namespace

TEST(HokuyoLaser, HandshakesAndStreamsOverTcp) {
  EmulatorServer server(factory());
  server.start_tcp();
  HokuyoLaser laser(fast_params(), make_tcp_stream("127.0.0.1", server.port()));
  laser.configure();
  EXPECT_EQ(laser.sensor_params().amax, 1080);
  EXPECT_EQ(laser.sensor_info().at("PROT"), "SCIP 2.0");
  laser.start();
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 5, s), 5);
  ASSERT_EQ(s.ranges_m.size(), 1081u);
  EXPECT_NEAR(s.angle_min_rad, -135.0 * M_PI / 180.0, 1e-5);
  EXPECT_NEAR(s.angle_increment_rad, 0.25 * M_PI / 180.0, 1e-6);
  EXPECT_FLOAT_EQ(s.ranges_m[540], 1.5f);
  EXPECT_FLOAT_EQ(s.ranges_m[100], 3.0f);
  EXPECT_TRUE(std::isinf(s.ranges_m[10]));
  EXPECT_EQ(s.intensities.size(), 1081u);
  EXPECT_EQ(laser.health().state, att::hal::HealthState::kOk);
  // the stamp is mapped onto the host clock: recent, and never in the future
  const auto age = std::chrono::steady_clock::now() - s.header.stamp;
  EXPECT_GE(age.count(), 0);
  EXPECT_LT(age, 200ms);
  laser.stop();
}

TEST(HokuyoLaser, SkipsCorruptScansAndCountsThem) {
  EmulatorFaults f;
  f.garble_probability = 0.3;
  f.checksum_probability = 0.2;
  f.truncate_probability = 0.1;
  Rig rig(f);
  HokuyoLaser& laser = *rig.laser;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 20, s, 10s), 20);
  EXPECT_GT(laser.counters().errors, 0u);
  EXPECT_FLOAT_EQ(s.ranges_m[540], 1.5f);  // what does come through is intact
}

TEST(HokuyoLaser, AGarbledScanIsReportedByTheReadThatDropsIt) {
  EmulatorFaults f;
  f.garble_probability = 1.0;  // every scan
  Rig rig(f);
  HokuyoLaser& laser = *rig.laser;
  att::hal::LaserScan s;
  // the read that meets a garbled scan returns without a sample, the health naming it
  // (so the daemon reports it then, not a stale threshold later)
  att::hal::ReadStatus st = att::hal::ReadStatus::kOk;
  for (int i = 0; i < 50 && laser.health().state == att::hal::HealthState::kOk; ++i) st = laser.read(s, 200ms);
  EXPECT_EQ(st, att::hal::ReadStatus::kTimeout);
  EXPECT_EQ(laser.health().state, att::hal::HealthState::kDegraded);
  EXPECT_NE(laser.health().reason.find("scan dropped"), std::string::npos) << laser.health().reason;
  EXPECT_GT(laser.counters().errors, 0u);
  EXPECT_EQ(laser.counters().samples, 0u);
}

TEST(HokuyoLaser, AReaderThatRunsLateTakesTheScansThatArrivedMeanwhile) {
  Rig rig(EmulatorFaults{});
  HokuyoLaser& laser = *rig.laser;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 3, s), 3);
  std::this_thread::sleep_for(150ms);  // ~6 scans at 40 Hz wait in the socket (stall_timeout_s 0.3)
  // a read whose deadline has already passed (timeout 0) still takes what is there
  EXPECT_EQ(laser.read(s, 0ms), att::hal::ReadStatus::kOk);
  EXPECT_EQ(s.ranges_m.size(), 1081u);
}

TEST(HokuyoLaser, ReconnectsAfterTheConnectionDrops) {
  EmulatorFaults f;
  f.drop_after_scans = 8;
  Rig rig(f);
  HokuyoLaser& laser = *rig.laser;
  EmulatorServer& server = rig.server;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 20, s, 10s), 20);  // needs at least two reconnects
  EXPECT_GE(laser.counters().reconnects, 2u);
  EXPECT_GE(server.connections(), 3u);
}

TEST(HokuyoLaser, RestartsASensorThatStopsStreaming) {
  EmulatorFaults f;
  f.stall_after_scans = 5;
  Rig rig(f);
  HokuyoLaser& laser = *rig.laser;
  EmulatorServer& server = rig.server;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 5, s), 5);
  // the 6th scan never comes on this connection: restart, then reconnect (fresh emulator)
  ASSERT_EQ(read_n(laser, 3, s, 10s), 3);
  EXPECT_GE(laser.counters().errors, 1u);
  EXPECT_GE(server.connections(), 2u);
}

TEST(HokuyoLaser, StatusErrorsDegradeAndRecover) {
  EmulatorFaults f;
  f.status_error_probability = 0.2;
  Rig rig(f);
  HokuyoLaser& laser = *rig.laser;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 15, s, 10s), 15);
  EXPECT_GT(laser.counters().errors, 0u);
}

// The emulator in-process behind a ByteStream, for streams that change when its frames
// arrive: replies to commands are queued at once; the subclass's read_some() decides the rest.
class InProcessEmulatorStream : public ByteStream {
 public:
  InProcessEmulatorStream() : emu_(emulator_model("utm30lx"), room), t0_(std::chrono::steady_clock::now()) {}
  bool open(std::string&) override { return open_ = true; }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  bool write_all(std::string_view bytes) override {
    out_ += emu_.on_bytes(bytes, now());
    return true;
  }
  std::string describe() const override { return "in-process emulator"; }

 protected:
  double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  /// Hands up to size of the queued bytes to the reader.
  long take(char* buf, std::size_t size) {
    const std::size_t n = std::min(size, out_.size());
    out_.copy(buf, n);
    out_.erase(0, n);
    return static_cast<long>(n);
  }
  ScipEmulator emu_;
  std::string out_;

 private:
  bool open_ = false;
  std::chrono::steady_clock::time_point t0_;
};

// After `stall_after` scans the emulator goes quiet until the host sends QT, and the scan
// frame that was on the wire when QT went out arrives after it (as on a real link: QT does
// not recall bytes already sent).
class LateFrameStream final : public InProcessEmulatorStream {
 public:
  explicit LateFrameStream(long stall_after) : stall_after_(stall_after) {}
  bool write_all(std::string_view bytes) override {
    if (bytes.substr(0, 2) == "QT" && quiet_) {
      out_ += last_frame_;  // the frame in flight
      quiet_ = false;
      stall_after_ = -1;
    }
    return InProcessEmulatorStream::write_all(bytes);
  }
  long read_some(char* buf, std::size_t size, std::chrono::milliseconds timeout) override {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (out_.empty() && std::chrono::steady_clock::now() < until) {
      const std::string f = emu_.tick(now());
      if (!f.empty()) {
        last_frame_ = f;
        if (stall_after_ >= 0 && ++frames_ > stall_after_) quiet_ = true;
        if (!quiet_) out_ += f;
      }
      if (out_.empty()) std::this_thread::sleep_for(2ms);
    }
    return take(buf, size);
  }

 private:
  long stall_after_;
  long frames_ = 0;
  bool quiet_ = false;
  std::string last_frame_;
};

// Every frame from the hold_at-th on is held back for hold_ms: a reading host (or link)
// that stalled. They then arrive late, in a burst.
class HeldStream final : public InProcessEmulatorStream {
 public:
  HeldStream(long hold_at, int hold_ms) : hold_at_(hold_at), hold_(hold_ms) {}
  long read_some(char* buf, std::size_t size, std::chrono::milliseconds timeout) override {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const std::string f = emu_.tick(now());
      if (!f.empty()) {
        if (++frames_ == hold_at_) release_ = std::chrono::steady_clock::now() + hold_;
        out_ += f;
      }
      const auto t = std::chrono::steady_clock::now();
      if (!out_.empty() && t >= release_) break;
      if (t >= until) return 0;
      std::this_thread::sleep_for(2ms);
    }
    return take(buf, size);
  }

 private:
  long hold_at_;
  std::chrono::milliseconds hold_;
  long frames_ = 0;
  std::chrono::steady_clock::time_point release_{};
};

TEST(HokuyoLaser, ScansDeliveredLateKeepTheirStampsAndAreNoClockJump) {
  HokuyoParams p = fast_params();
  p.stall_timeout_s = 2.0;  // the hold is a late delivery, not a stopped sensor
  HokuyoLaser laser(p, std::make_unique<HeldStream>(3, 800));
  laser.configure();
  laser.start();
  att::hal::LaserScan s;
  std::vector<att::hal::Time> stamps;
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (stamps.size() < 30 && std::chrono::steady_clock::now() < end) {
    if (laser.read(s, 500ms) == att::hal::ReadStatus::kOk) stamps.push_back(s.header.stamp);
  }
  ASSERT_EQ(stamps.size(), 30u);
  // before: the first held scan, 0.8 s late, read as "sensor clock jumped back by 8xx ms"
  EXPECT_EQ(laser.counters().errors, 0u) << laser.health().reason;
  EXPECT_EQ(laser.health().state, att::hal::HealthState::kOk) << laser.health().reason;
  // the held scans keep the times they were taken at: 25 ms apart, no 0.8 s hole
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    const double gap_ms = std::chrono::duration<double, std::milli>(stamps[i] - stamps[i - 1]).count();
    EXPECT_GT(gap_ms, 10.0) << "scan " << i;
    EXPECT_LT(gap_ms, 200.0) << "scan " << i;
  }
}

TEST(HokuyoLaser, AScanFrameArrivingAfterQuitIsNotTakenForTheRestartsAnswer) {
  HokuyoLaser laser(fast_params(), std::make_unique<LateFrameStream>(5));
  laser.configure();
  laser.start();
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 5, s), 5);
  // the sensor goes quiet: the driver restarts the measurement (QT, then MD) on the same
  // connection; the late frame carries status 99 and the same echo as the new MD
  ASSERT_EQ(read_n(laser, 3, s), 3);
  EXPECT_GE(laser.counters().errors, 1u);
  EXPECT_EQ(laser.counters().reconnects, 0u) << laser.health().reason;
}

TEST(HokuyoLaser, ASensorClockJumpIsNamedAndReanchoredAtOnce) {
  Rig rig(EmulatorFaults{});
  HokuyoLaser& laser = *rig.laser;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 5, s), 5);
  rig.server.jump_clock(-5000);  // the sensor's clock goes back 5 s
  bool named = false;
  for (int i = 0; i < 20 && !named; ++i) {
    ASSERT_EQ(read_n(laser, 1, s), 1);
    const auto h = laser.health();
    // the size named is the sensor's 5 s less the milliseconds between two of its stamps: 4.9-5.1 s
    const std::string tag = "clock jumped back by ";
    const auto at = h.reason.find(tag);
    const long ms = at == std::string::npos ? 0 : std::strtol(h.reason.c_str() + at + tag.size(), nullptr, 10);
    named = h.state == att::hal::HealthState::kDegraded && ms >= 4900 && ms <= 5100;
    // never stamped seconds in the past: re-anchored on the scan that showed the jump
    EXPECT_LT(std::chrono::steady_clock::now() - s.header.stamp, 500ms);
  }
  EXPECT_TRUE(named) << laser.health().reason;
  // 1 s without another jump clears it
  std::this_thread::sleep_for(1100ms);
  ASSERT_EQ(read_n(laser, 3, s), 3);
  EXPECT_EQ(laser.health().state, att::hal::HealthState::kOk) << laser.health().reason;
}

TEST(HokuyoLaser, TheEmulatorSaysWhenAnUnplugTookEffect) {
  // the cable is cut in the middle of the next scan, not when asked for: the fault
  // campaign measures detection from the cut (fault_effect_s), so that moment must be
  // after the request, and the driver cannot have seen a fault before it
  Rig rig(EmulatorFaults{});
  HokuyoLaser& laser = *rig.laser;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 5, s), 5);
  EXPECT_EQ(rig.server.fault_effect_s(), 0.0);
  const auto asked = std::chrono::steady_clock::now();
  rig.server.set_unplugged(true);
  const auto until = asked + 1s;
  while (rig.server.fault_effect_s() == 0.0 && std::chrono::steady_clock::now() < until) laser.read(s, 20ms);
  const double cut = rig.server.fault_effect_s();
  ASSERT_GT(cut, std::chrono::duration<double>(asked.time_since_epoch()).count());
  // and at most a scan period (25 ms) plus one emulator loop (20 ms) after it
  EXPECT_LT(cut - std::chrono::duration<double>(asked.time_since_epoch()).count(), 0.2);
  // the driver finds the cut connection
  const auto until2 = std::chrono::steady_clock::now() + 1s;
  while (laser.health().state == att::hal::HealthState::kOk && std::chrono::steady_clock::now() < until2) laser.read(s, 20ms);
  EXPECT_NE(laser.health().state, att::hal::HealthState::kOk);
  rig.server.set_unplugged(false);
  ASSERT_EQ(read_n(laser, 3, s, 10s), 3);
}

TEST(HokuyoLaser, BabblingIsSurvivedAndStreamingComesBack) {
  Rig rig(EmulatorFaults{});
  HokuyoLaser& laser = *rig.laser;
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 5, s), 5);
  EmulatorFaults babble;
  babble.babble_probability = 1;
  rig.server.set_faults(babble);
  // named as garbage by the first read that gets it, not only once scans are missing
  // long enough; a read of 50 ms gets it (the sensor babbles every 25 ms)
  const auto asked = std::chrono::steady_clock::now();
  bool named = false;
  while (!named && std::chrono::steady_clock::now() < asked + 500ms) {
    laser.read(s, 50ms);
    named = laser.health().reason.find("garbage from the sensor") != std::string::npos;
  }
  EXPECT_TRUE(named) << laser.health().reason;
  EXPECT_NE(laser.health().state, att::hal::HealthState::kOk);
  // the server says when the first babble went out: after the request
  EXPECT_GT(rig.server.fault_effect_s(), std::chrono::duration<double>(asked.time_since_epoch()).count());
  rig.server.set_faults({});
  ASSERT_EQ(read_n(laser, 10, s, 10s), 10);
  EXPECT_FLOAT_EQ(s.ranges_m[540], 1.5f);
}

TEST(HokuyoLaser, FailsClearlyWhenNothingListens) {
  EmulatorServer server(factory());
  server.start_tcp();
  const int port = server.port();
  server.stop();
  HokuyoLaser laser(fast_params(), make_tcp_stream("127.0.0.1", port));
  try {
    laser.configure();
    FAIL() << "configure() should throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos) << e.what();
  }
  EXPECT_EQ(laser.health().state, att::hal::HealthState::kFailed);
  // read() does not block past its timeout and reports the error
  att::hal::LaserScan s;
  const auto t0 = std::chrono::steady_clock::now();
  laser.read(s, 100ms);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
}

TEST(HokuyoLaser, StreamsOverAPseudoTerminal) {
  EmulatorServer server(factory());
  server.start_pty();
  HokuyoParams p = fast_params();
  p.transport = "serial";
  HokuyoLaser laser(p, make_serial_stream(server.pty_path(), 115200));
  laser.configure();
  laser.start();
  att::hal::LaserScan s;
  ASSERT_EQ(read_n(laser, 5, s), 5);
  EXPECT_FLOAT_EQ(s.ranges_m[545], 1.5f);
}
