// Runs INSIDE the qemu guest (Debian kernel, vcan0), statically linked from the same
// drivers/canopen sources as the daemon: the real SocketCAN transport, the CANopen
// master and three simulated CiA 402 drives, each on its own CAN_RAW socket.
//
// Checks, in order (each prints "STEP <name> ok" or "CANTEST FAIL: <why>"):
//   raw      SocketCAN: send/receive between sockets, no own frames, filters, 29-bit and
//            RTR frames, kernel receive timestamps mapped onto the monotonic clock
//   enable   the master brings all drives to Operation enabled (NMT, SDO, PDO mapping)
//   home     homing made every joint read home_rad (0) although the encoders read 12345
//   move     a profile-position move reaches the target; JointStates match the drives
//   limits   an out-of-range target is clamped to the joint limit
//   hold     heartbeat loss of one drive: health degraded/failed, the others hold
//   recover  the drive comes back: re-init, health ok, a new command moves again
// Prints "CANTEST PASS" and exits 0 when all pass.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "drivers/canopen/cia402_sim_drive.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/canopen/socketcan.hpp"
#include "hal/geometry.hpp"

using namespace att;
using namespace att::drivers::canopen;
using namespace std::chrono_literals;

namespace {

hal::Time g_start;

double elapsed() { return hal::to_seconds(hal::Clock::now() - g_start); }

[[noreturn]] void fail(const std::string& why) {
  std::printf("CANTEST FAIL: %s (t=%.2f s)\n", why.c_str(), elapsed());
  std::fflush(stdout);
  std::exit(1);
}

void check(bool ok, const std::string& why) {
  if (!ok) fail(why);
}

void step_ok(const char* name) {
  std::printf("STEP %s ok (t=%.2f s)\n", name, elapsed());
  std::fflush(stdout);
}

bool wait_for(const std::function<bool()>& pred, hal::Duration max) {
  const hal::Time end = hal::Clock::now() + max;
  while (hal::Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

CanFrame frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t b0) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.data[0] = b0;
  return f;
}

void raw_socketcan_checks(const std::string& ifname) {
  auto a = make_socketcan(ifname);
  auto b = make_socketcan(ifname);
  CanFrame f;
  while (b->receive(f, 0ms) == RxStatus::kOk) {
  }
  check(a->send(frame(0x123, 3, 0xAB)) == TxStatus::kOk, "raw: send failed");
  check(b->receive(f, 1s) == RxStatus::kOk, "raw: nothing received");
  check(f.id == 0x123 && f.dlc == 3 && f.data[0] == 0xAB && !f.extended && !f.rtr, "raw: wrong frame " + to_string(f));
  const hal::Time now = hal::Clock::now();
  check(f.stamp <= now && now - f.stamp < 1s, "raw: receive timestamp not on the monotonic clock");
  check(a->receive(f, 50ms) == RxStatus::kTimeout, "raw: own frame received");
  b->set_filters({{0x180, 0x780, false}});
  a->send(frame(0x601, 1, 1));
  a->send(frame(0x185, 1, 2));
  check(b->receive(f, 1s) == RxStatus::kOk && f.id == 0x185, "raw: filter let the wrong frame through");
  check(b->receive(f, 50ms) == RxStatus::kTimeout, "raw: filter passed 0x601");
  b->set_filters({});
  CanFrame ext = frame(0x1ABCDE01, 8, 0x55);
  ext.extended = true;
  a->send(ext);
  check(b->receive(f, 1s) == RxStatus::kOk && f.extended && f.id == 0x1ABCDE01 && f.dlc == 8, "raw: 29-bit frame");
  CanFrame rtr = frame(0x701, 1, 0);
  rtr.rtr = true;
  a->send(rtr);
  check(b->receive(f, 1s) == RxStatus::kOk && f.rtr && f.id == 0x701, "raw: RTR frame");
  check(a->counters().tx_frames == 5, "raw: tx counter");
  check(a->bus_state() == BusState::kErrorActive, "raw: bus state");
  step_ok("raw");
}

}  // namespace

int main(int argc, char** argv) {
  g_start = hal::Clock::now();
  const std::string ifname = argc > 1 ? argv[1] : "vcan0";
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  try {
    raw_socketcan_checks(ifname);

    CanopenParams p;
    apply_geometry(p, hal::RobotGeometry());
    // Under TCG emulation the guest is slow: generous timeouts.
    p.heartbeat_producer_ms = 100;
    p.heartbeat_timeout_ms = 500;
    p.sdo_timeout_ms = 200;
    p.lost_failed_after_s = 1.0;
    p.drive_heartbeat_consumer_ms = 1500;
    std::array<std::unique_ptr<Cia402SimDrive>, 3> drives;
    for (std::size_t j = 0; j < 3; ++j) {
      SimDriveParams s;
      s.node_id = static_cast<std::uint8_t>(p.joints[j].node_id);
      const double cpr = std::abs(p.joints[j].counts_per_rad);
      s.max_velocity_counts_s = 1.5 * p.joints[j].max_velocity_rad_s * cpr;
      s.max_acceleration_counts_s2 = 1.5 * p.joints[j].max_acceleration_rad_s2 * cpr;
      s.initial_position_counts = 12345;
      drives[j] = std::make_unique<Cia402SimDrive>(make_socketcan(ifname), s);
      drives[j]->start();
    }
    CanopenMaster master(p, make_socketcan(ifname));
    master.start();

    check(wait_for([&] { return master.all_running(); }, 20s), "enable: " + master.health().reason);
    for (auto& d : drives) check(d->state() == State402::kOperationEnabled, "enable: drive not enabled");
    step_ok("enable");

    check(wait_for([&] { return master.health().state == hal::HealthState::kOk; }, 2s), "enable: health " + master.health().reason);
    const bool homed = wait_for(
        [&] {
          const auto s0 = master.latest();
          if (!s0) return false;
          for (std::size_t j = 0; j < 3; ++j) {
            if (!drives[j]->homed() || !s0->valid[j] || std::abs(s0->position_rad[j]) > 1e-6) return false;
          }
          return true;
        },
        2s);
    check(homed, "home: a joint is not at home");
    for (auto& d : drives) check(d->position_counts() == 0, "home: drive encoder not at the home offset");
    step_ok("home");

    hal::JointCommand c;
    c.target_rad = {0.3, -0.4, 0.2};
    master.command(c);
    auto at = [&](const std::array<double, 3>& q, double tol) {
      const auto s = master.latest();
      if (!s) return false;
      for (std::size_t j = 0; j < 3; ++j) {
        if (!s->valid[j] || std::abs(s->position_rad[j] - q[j]) > tol) return false;
      }
      return true;
    };
    check(wait_for([&] { return at(c.target_rad, 1e-3); }, 15s), "move: target not reached");
    std::this_thread::sleep_for(100ms);
    const auto s1 = master.latest();
    for (std::size_t j = 0; j < 3; ++j) {
      const double drive_rad = p.joints[j].to_rad(drives[j]->position_counts());
      check(std::abs(drive_rad - s1->position_rad[j]) < 1e-3, "move: JointStates disagree with the drive");
    }
    std::printf("move: read back %.4f %.4f %.4f rad\n", s1->position_rad[0], s1->position_rad[1], s1->position_rad[2]);
    step_ok("move");

    c.target_rad = {0.0, -5.0, 0.0};
    master.command(c);
    const double pan_min = p.joints[1].min_rad;
    check(wait_for([&] { return at({0.0, pan_min, 0.0}, 1e-3); }, 15s), "limits: not clamped to the joint limit");
    step_ok("limits");

    c.target_rad = {0.0, 1.0, 0.0};
    master.command(c);
    std::this_thread::sleep_for(300ms);
    drives[0]->set_silent(true);
    check(wait_for([&] { return master.health().state != hal::HealthState::kOk; }, 5s), "hold: loss not detected");
    const std::string reason = master.health().reason;
    check(reason.find("torso_yaw") != std::string::npos && reason.find("heartbeat") != std::string::npos,
          "hold: reason '" + reason + "'");
    std::printf("hold: health %s: %s\n", hal::to_string(master.health().state), reason.c_str());
    std::this_thread::sleep_for(1000ms);  // let neck pan decelerate and stop
    const double pan_held = master.latest()->position_rad[1];
    check(pan_held < 0.99, "hold: neck pan did not stop");
    c.target_rad = {0.0, -1.0, 0.4};
    master.command(c);
    std::this_thread::sleep_for(700ms);
    check(std::abs(master.latest()->position_rad[1] - pan_held) < 1e-4, "hold: neck pan moved during the hold");
    check(master.health().state == hal::HealthState::kFailed, "hold: health not failed after 1 s lost");
    step_ok("hold");

    drives[0]->set_silent(false);
    check(wait_for([&] { return master.all_running(); }, 15s), "recover: " + master.health().reason);
    check(wait_for([&] { return master.health().state == hal::HealthState::kOk; }, 2s), "recover: health");
    c.target_rad = {0.1, 0.1, 0.1};
    master.command(c);
    check(wait_for([&] { return at(c.target_rad, 1e-3); }, 15s), "recover: move after recovery");
    const CanopenCounters k = master.canopen_counters();
    std::printf("counters: cycles %llu sync %llu tpdo %llu rpdo %llu sdo %llu hb_losses %llu reinits %llu overruns %llu max_late_us %.0f\n",
                static_cast<unsigned long long>(k.cycles), static_cast<unsigned long long>(k.sync_sent),
                static_cast<unsigned long long>(k.tpdo_received), static_cast<unsigned long long>(k.rpdo_sent),
                static_cast<unsigned long long>(k.sdo_requests), static_cast<unsigned long long>(k.heartbeat_losses),
                static_cast<unsigned long long>(k.reinits), static_cast<unsigned long long>(k.cycle_overruns),
                static_cast<double>(k.max_lateness_ns) / 1e3);
    step_ok("recover");

    master.stop();
    for (auto& d : drives) d->stop();
  } catch (const std::exception& e) {
    fail(std::string("exception: ") + e.what());
  }
  std::printf("CANTEST PASS\n");
  return 0;
}
