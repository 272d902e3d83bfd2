// The CANopen master against three simulated CiA 402 drives on the in-process bus, in
// stepped simulated time (1 ms steps), plus one short real-time run of the fake set.
#include "drivers/canopen/master.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "drivers/canopen/cia402_sim_drive.hpp"
#include "drivers/canopen/factory.hpp"
#include "drivers/canopen/inproc_bus.hpp"

namespace att::drivers::canopen {
namespace {

using namespace std::chrono_literals;

CanopenParams test_params() {
  CanopenParams p;
  apply_geometry(p, hal::RobotGeometry());
  p.lost_failed_after_s = 0.5;
  return p;
}

struct Rig {
  explicit Rig(CanopenParams p = test_params()) : bus(InProcBus::create()) {
    for (std::size_t j = 0; j < hal::kJointCount; ++j) {
      drives[j] = std::make_unique<Cia402SimDrive>(bus->endpoint("d" + std::to_string(j)),
                                                   sim_drive_params_for(p.joints[j]));
    }
    master = std::make_unique<CanopenMaster>(p, bus->endpoint("master", 1024));
    master->start_stepped(t);
  }
  void tick() {
    t += 1ms;
    for (auto& d : drives) d->step(t);
    master->step(t);
  }
  void run(hal::Duration d) {
    const hal::Time end = t + d;
    while (t < end) tick();
  }
  bool run_until(const std::function<bool()>& pred, hal::Duration max) {
    const hal::Time end = t + max;
    while (t < end) {
      tick();
      if (pred()) return true;
    }
    return false;
  }
  void command(std::array<double, 3> q, std::array<double, 3> v = {0, 0, 0}, bool hold = false) {
    hal::JointCommand c;
    c.header.stamp = t;
    c.target_rad = q;
    c.max_velocity_rad_s = v;
    c.hold = hold;
    master->command(c);
  }
  hal::JointStates state() const {
    const auto s = master->latest();
    EXPECT_TRUE(s);
    return s ? *s : hal::JointStates{};
  }
  void bring_up() {
    ASSERT_TRUE(run_until([&] { return master->all_running(); }, 2s)) << master->health().reason;
    run(30ms);
  }
  double cpr(std::size_t j) const { return std::abs(master->params().joints[j].counts_per_rad); }

  hal::Time t{};
  std::shared_ptr<InProcBus> bus;
  std::array<std::unique_ptr<Cia402SimDrive>, 3> drives;
  std::unique_ptr<CanopenMaster> master;
};

TEST(CanopenMaster, BringUpConfiguresEnablesAndHomes) {
  Rig r;
  EXPECT_EQ(r.master->health().state, hal::HealthState::kDegraded);
  r.bring_up();
  EXPECT_EQ(r.master->health().state, hal::HealthState::kOk) << r.master->health().reason;
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(r.drives[j]->state(), State402::kOperationEnabled);
    EXPECT_EQ(r.drives[j]->nmt_state(), NmtState::kOperational);
    EXPECT_TRUE(r.drives[j]->homed());
    EXPECT_EQ(r.drives[j]->mode(), kModeProfilePosition);
    EXPECT_EQ(r.drives[j]->heartbeat_ms(), r.master->params().heartbeat_producer_ms);
    EXPECT_EQ(r.drives[j]->position_counts(), 0);  // was 12345 before homing: home_rad = 0
    const DriveStatus s = r.master->drive_status(j);
    EXPECT_EQ(s.link, LinkState::kRunning);
    EXPECT_TRUE(s.homed);
  }
  const hal::JointStates s = r.state();
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_TRUE(s.valid[j]);
    EXPECT_NEAR(s.position_rad[j], 0.0, 1e-9);
  }
  const CanopenCounters c = r.master->canopen_counters();
  EXPECT_GT(c.sync_sent, 0u);
  EXPECT_GT(c.tpdo_received, 0u);
  EXPECT_EQ(c.sdo_aborts, 0u);
  EXPECT_EQ(c.sdo_timeouts, 0u);
}

TEST(CanopenMaster, ProfileMoveReachesTargetWithinSpeedLimit) {
  Rig r;
  r.bring_up();
  for (auto& d : r.drives) d->reset_peak_velocity();
  const std::array<double, 3> target{0.5, -0.8, 0.3};
  r.command(target, {0.4, 0, 0});  // torso slower than its limit; the others at their limit
  std::uint64_t last_seq = r.state().header.seq;
  r.run(300ms);
  EXPECT_GT(r.state().header.seq, last_seq + 25);  // a state per 10 ms cycle
  ASSERT_TRUE(r.run_until(
      [&] {
        const auto s = r.state();
        for (std::size_t j = 0; j < 3; ++j) {
          if (std::abs(s.position_rad[j] - target[j]) > 1e-4) return false;
        }
        return true;
      },
      3s));
  const auto& lim = hal::RobotGeometry().limits;
  EXPECT_LE(r.drives[0]->peak_velocity_counts_s(), 0.4 * r.cpr(0) * 1.001);
  EXPECT_GT(r.drives[0]->peak_velocity_counts_s(), 0.4 * r.cpr(0) * 0.9);
  for (std::size_t j = 1; j < 3; ++j) {
    EXPECT_LE(r.drives[j]->peak_velocity_counts_s(), lim[j].max_velocity_rad_s * r.cpr(j) * 1.001);
  }
  // Velocity estimate while still: zero.
  r.run(100ms);
  for (double v : r.state().velocity_rad_s) EXPECT_NEAR(v, 0.0, 1e-9);
}

TEST(CanopenMaster, LimitsEnforcedWhateverIsCommanded) {
  Rig r;
  r.bring_up();
  for (auto& d : r.drives) d->reset_peak_velocity();
  r.command({5.0, -9.0, 2.0}, {100, 100, 100});
  r.run(3s);
  const auto& lim = hal::RobotGeometry().limits;
  const auto s = r.state();
  EXPECT_NEAR(s.position_rad[0], lim[0].max_rad, 1e-4);
  EXPECT_NEAR(s.position_rad[1], lim[1].min_rad, 1e-4);
  EXPECT_NEAR(s.position_rad[2], lim[2].max_rad, 1e-4);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_LE(r.drives[j]->peak_velocity_counts_s(), lim[j].max_velocity_rad_s * r.cpr(j) * 1.001) << j;
  }
  EXPECT_GT(r.master->canopen_counters().targets_clamped, 0u);
  // A NaN target is refused: the head holds.
  const auto before = r.state().position_rad;
  r.command({std::nan(""), 0.0, 0.0});
  r.run(500ms);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_NEAR(r.state().position_rad[j], before[j], 1e-4);
  EXPECT_GT(r.master->canopen_counters().bad_commands, 0u);
  // Explicit hold while moving: the joint stops short of the target.
  r.command({0.0, 0.0, 0.0});
  r.run(200ms);
  r.command({0.0, 0.0, 0.0}, {}, true);
  r.run(1s);
  const double held = r.state().position_rad[1];
  EXPECT_GT(std::abs(held), 0.05);
  r.run(500ms);
  EXPECT_NEAR(r.state().position_rad[1], held, 1e-6);
}

TEST(CanopenMaster, HeartbeatLossHoldsDegradesFailsAndRecovers) {
  Rig r;
  r.bring_up();
  r.command({0.0, 1.2, 0.0});
  r.run(200ms);  // neck pan moving
  r.drives[0]->set_silent(true);  // torso drive: cable cut
  ASSERT_TRUE(r.run_until([&] { return r.master->health().state != hal::HealthState::kOk; }, 500ms));
  hal::Health h = r.master->health();
  EXPECT_EQ(h.state, hal::HealthState::kDegraded);
  EXPECT_NE(h.reason.find("torso_yaw"), std::string::npos) << h.reason;
  EXPECT_NE(h.reason.find("heartbeat"), std::string::npos) << h.reason;
  EXPECT_FALSE(r.state().valid[0]);
  // The others hold: neck pan stops (well before its 1.2 rad target) and stays.
  r.run(500ms);
  const double pan = r.state().position_rad[1];
  EXPECT_LT(pan, 1.1);
  r.command({0.0, -1.0, 0.3});  // ignored while holding
  r.run(300ms);
  EXPECT_NEAR(r.state().position_rad[1], pan, 1e-6);
  EXPECT_NEAR(r.state().position_rad[2], 0.0, 1e-6);
  h = r.master->health();
  EXPECT_EQ(h.state, hal::HealthState::kFailed) << h.reason;  // lost > lost_failed_after_s
  EXPECT_GE(r.master->canopen_counters().heartbeat_losses, 1u);

  // The drive comes back: re-init, no re-homing (it did not reboot), all running.
  r.drives[0]->set_silent(false);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 2s)) << r.master->health().reason;
  r.run(50ms);
  EXPECT_EQ(r.master->health().state, hal::HealthState::kOk) << r.master->health().reason;
  EXPECT_GE(r.master->canopen_counters().reinits, 1u);
  EXPECT_TRUE(r.state().valid[0]);
  // The stale command does not start a move; a new one does.
  r.run(300ms);
  EXPECT_NEAR(r.state().position_rad[1], pan, 1e-6);
  r.command({0.2, -1.0, 0.3});
  r.run(2s);
  EXPECT_NEAR(r.state().position_rad[0], 0.2, 1e-4);
  EXPECT_NEAR(r.state().position_rad[1], -1.0, 1e-4);
}

TEST(CanopenMaster, EmcyFaultResetAndGivingUp) {
  Rig r;
  r.bring_up();
  r.drives[2]->inject_fault(0x7300);
  r.run(30ms);
  EXPECT_EQ(r.master->canopen_counters().emcy, 1u);
  EXPECT_EQ(r.master->drive_status(2).last_emcy_code, 0x7300);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 2s)) << r.master->health().reason;
  EXPECT_EQ(r.drives[2]->state(), State402::kOperationEnabled);
  EXPECT_GE(r.master->canopen_counters().fault_resets, 1u);
  r.run(50ms);
  EXPECT_EQ(r.master->health().state, hal::HealthState::kOk);
  // A fault that cannot be reset: after max_fault_resets the drive is parked in fault.
  r.drives[2]->set_sticky_fault(true);
  r.drives[2]->inject_fault(0x2310);
  r.run(2s);
  const hal::Health h = r.master->health();
  EXPECT_EQ(h.state, hal::HealthState::kFailed);
  EXPECT_NE(h.reason.find("neck_tilt"), std::string::npos) << h.reason;
  EXPECT_NE(h.reason.find("fault persists after 3 resets (last EMCY 0x2310)"), std::string::npos) << h.reason;
  EXPECT_EQ(r.master->drive_status(2).link, LinkState::kFailed);
  hal::DriverCounters dc = r.master->counters();
  EXPECT_GE(dc.errors, 2u);
}

TEST(CanopenMaster, PersistentFaultIsRetriedWithBackoffAndRecoversWhenItClears) {
  Rig r;  // fault_retry_s 0.25, fault_retry_max_s 2 (defaults)
  r.bring_up();
  r.drives[1]->set_sticky_fault(true);
  r.drives[1]->inject_fault(0x7300);
  ASSERT_TRUE(r.run_until([&] { return r.master->drive_status(1).link == LinkState::kFailed; }, 1s))
      << r.master->health().reason;
  const std::uint64_t parked_at = r.master->canopen_counters().fault_resets;
  EXPECT_EQ(parked_at, 3u);  // the quick resets
  // 6 s with the fault: parked throughout (failed, the drive disabled and in fault), and
  // the further resets spaced out: 0.25, 0.5, 1, 2 s apart (plus 0.1 s each for the
  // reset to be refused) -> 4 in 6 s (one every few cycles would be hundreds).
  for (int i = 0; i < 60; ++i) {
    r.run(100ms);
    ASSERT_EQ(r.master->health().state, hal::HealthState::kFailed) << i;
    ASSERT_EQ(r.drives[1]->state(), State402::kFault) << i;
  }
  const std::uint64_t retries = r.master->canopen_counters().fault_resets - parked_at;
  EXPECT_GE(retries, 4u);
  EXPECT_LE(retries, 6u);
  EXPECT_NE(r.master->health().reason.find("neck_pan (node 2): failed: fault persists"), std::string::npos)
      << r.master->health().reason;
  // The fault clears: recovered by itself within the longest interval (2 s) plus the
  // reset and the enable walk, and the head holds where it is.
  const double pos = r.state().position_rad[1];
  r.drives[1]->set_sticky_fault(false);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 2500ms)) << r.master->health().reason;
  r.run(50ms);
  EXPECT_EQ(r.master->health().state, hal::HealthState::kOk) << r.master->health().reason;
  EXPECT_EQ(r.drives[1]->state(), State402::kOperationEnabled);
  EXPECT_NEAR(r.state().position_rad[1], pos, 1e-3);
  EXPECT_TRUE(r.state().valid[1]);
}

TEST(CanopenMaster, ParkedDriveWithoutRetriesWaitsForRearm) {
  CanopenParams p = test_params();
  p.fault_retry_s = 0;  // no retries: parked until rearm()
  Rig r(p);
  r.bring_up();
  EXPECT_EQ(r.master->rearm(), 0);  // nothing failed: a no-op
  r.run(50ms);
  EXPECT_TRUE(r.master->all_running());
  r.drives[0]->set_sticky_fault(true);
  r.drives[0]->inject_fault(0x7300);
  ASSERT_TRUE(r.run_until([&] { return r.master->drive_status(0).link == LinkState::kFailed; }, 1s));
  EXPECT_NE(r.master->health().reason.find("disabled until re-armed"), std::string::npos) << r.master->health().reason;
  const std::uint64_t resets = r.master->canopen_counters().fault_resets;
  r.drives[0]->set_sticky_fault(false);  // the fault is gone, but no reset is tried
  r.run(3s);
  EXPECT_EQ(r.master->canopen_counters().fault_resets, resets);
  EXPECT_EQ(r.master->drive_status(0).link, LinkState::kFailed);
  EXPECT_EQ(r.master->rearm(), 1);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 500ms)) << r.master->health().reason;
  EXPECT_EQ(r.master->canopen_counters().fault_resets, resets + 1);
  // Re-armed: the resets are counted afresh (a new fault gets its 3 quick resets again).
  r.drives[0]->inject_fault(0x7300);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 1s)) << r.master->health().reason;
}

TEST(CanopenMaster, BusOffReportedAndRecovered) {
  Rig r;
  r.bring_up();
  r.bus->set_bus_off(true);
  r.run(50ms);
  hal::Health h = r.master->health();
  EXPECT_EQ(h.state, hal::HealthState::kFailed);
  EXPECT_NE(h.reason.find("bus-off"), std::string::npos) << h.reason;
  EXPECT_EQ(r.master->canopen_counters().bus_off_events, 1u);
  r.run(500ms);
  r.bus->set_bus_off(false);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 3s)) << r.master->health().reason;
  r.run(50ms);
  EXPECT_EQ(r.master->health().state, hal::HealthState::kOk) << r.master->health().reason;
}

TEST(CanopenMaster, RebootedDriveIsRehomedAtItsLastPosition) {
  Rig r;
  r.bring_up();
  r.command({0.0, 0.4, 0.0});
  r.run(1500ms);
  ASSERT_NEAR(r.state().position_rad[1], 0.4, 1e-4);
  r.drives[1]->power_cycle(r.t);  // encoder restarts at 0
  r.run(20ms);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 2s)) << r.master->health().reason;
  r.run(50ms);
  EXPECT_TRUE(r.drives[1]->homed());
  EXPECT_NEAR(r.state().position_rad[1], 0.4, 1e-3);
  EXPECT_GE(r.master->canopen_counters().reinits, 1u);
}

TEST(CanopenMaster, DrivesStopWhenTheMasterGoesQuiet) {
  Rig r;
  r.bring_up();
  for (std::size_t j = 0; j < 3; ++j) EXPECT_NE(r.drives[j]->heartbeat_ms(), 0);
  r.command({0.0, 1.5, 0.0});
  r.run(200ms);
  ASSERT_GT(std::abs(r.drives[1]->velocity_counts_s()), 0.0);
  // The master stops (crash, cable): only the drives keep running.
  for (int i = 0; i < 400; ++i) {
    r.t += 1ms;
    for (auto& d : r.drives) d->step(r.t);
  }
  for (auto& d : r.drives) {
    EXPECT_EQ(d->state(), State402::kFault);
    EXPECT_EQ(d->velocity_counts_s(), 0.0);
  }
  // The master comes back: EMCY 0x8130 seen, fault reset, running again.
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 3s)) << r.master->health().reason;
  EXPECT_GE(r.master->canopen_counters().emcy, 3u);
  EXPECT_EQ(r.master->drive_status(1).last_emcy_code, kEmcyHeartbeatError);
}

TEST(CanopenMaster, MissingProcessDataIsDetectedAndReconfigured) {
  Rig r;
  r.bring_up();
  r.bus->set_drop_filter([](const CanFrame& f) { return f.id == kCobTpdo1 + 3; });  // neck tilt's TPDO1
  r.run(400ms);
  EXPECT_FALSE(r.state().valid[2]);
  EXPECT_NE(r.master->health().state, hal::HealthState::kOk);
  EXPECT_NE(r.master->health().reason.find("no TPDO1"), std::string::npos) << r.master->health().reason;
  r.bus->set_drop_filter(nullptr);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 2s)) << r.master->health().reason;
  r.run(30ms);
  EXPECT_TRUE(r.state().valid[2]);
  EXPECT_GE(r.master->canopen_counters().reinits, 1u);
}

TEST(CanopenMaster, MissingDriveIsReportedNotFatal) {
  CanopenParams p = test_params();
  Rig r(p);
  r.drives[1]->set_silent(true);
  r.run(1500ms);
  EXPECT_TRUE(r.master->drive_status(0).link == LinkState::kRunning);
  EXPECT_EQ(r.master->drive_status(1).link, LinkState::kWaitBoot);
  const hal::Health h = r.master->health();
  EXPECT_NE(h.state, hal::HealthState::kOk);
  EXPECT_NE(h.reason.find("no boot-up"), std::string::npos) << h.reason;
  r.drives[1]->set_silent(false);
  ASSERT_TRUE(r.run_until([&] { return r.master->all_running(); }, 3s)) << r.master->health().reason;
}

TEST(CanopenMaster, RejectsBadParams) {
  auto bus = InProcBus::create();
  CanopenParams p = test_params();
  p.joints[1].node_id = p.joints[0].node_id;
  EXPECT_THROW(CanopenMaster(p, bus->endpoint("m")), std::runtime_error);
  p = test_params();
  p.heartbeat_timeout_ms = p.heartbeat_producer_ms;
  EXPECT_THROW(CanopenMaster(p, bus->endpoint("m")), std::runtime_error);
  EXPECT_THROW(CanopenMaster(test_params(), nullptr), std::runtime_error);
}

TEST(CanopenMaster, RealTimeFakeSetFromConfig) {
  // As the daemon's registry does: the device map also holds `driver`, read first.
  config::Reader reader(YAML::Load("driver: canopen-sim\nsync_rate_hz: 100\njoints:\n  neck_tilt:\n    node_id: 7\n"),
                        "t.yaml");
  EXPECT_EQ(reader.get_string("driver", "sim", "driver"), "canopen-sim");
  auto fake = make_fake_canopen_joint_bus(reader, hal::RobotGeometry());
  EXPECT_EQ(fake->driver_name(), "canopen-sim");
  fake->configure();
  fake->start();
  hal::JointStates s;
  ASSERT_EQ(fake->read(s, 500ms), hal::ReadStatus::kOk);
  const hal::Time t0 = hal::Clock::now();
  while (!fake->master().all_running() && hal::Clock::now() - t0 < 3s) fake->read(s, 100ms);
  ASSERT_TRUE(fake->master().all_running()) << fake->health().reason;
  hal::JointCommand c;
  c.target_rad = {0.0, 0.1, -0.1};
  fake->command(c);
  const hal::Time t1 = hal::Clock::now();
  while (hal::Clock::now() - t1 < 2s) {
    ASSERT_NE(fake->read(s, 200ms), hal::ReadStatus::kTimeout);
    if (std::abs(s.position_rad[1] - 0.1) < 1e-3 && std::abs(s.position_rad[2] + 0.1) < 1e-3) break;
  }
  EXPECT_NEAR(s.position_rad[1], 0.1, 1e-3);
  EXPECT_NEAR(s.position_rad[2], -0.1, 1e-3);
  EXPECT_EQ(fake->drive(2).node_id(), 7);
  EXPECT_EQ(fake->health().state, hal::HealthState::kOk) << fake->health().reason;
  fake->stop();
  fake->read(s, 0ms);  // a state published before stop() may still be pending
  const hal::Time t2 = hal::Clock::now();
  EXPECT_EQ(fake->read(s, 5s), hal::ReadStatus::kTimeout);  // returns at once: stopped
  EXPECT_LT(hal::Clock::now() - t2, 1s);
}

}  // namespace
}  // namespace att::drivers::canopen
