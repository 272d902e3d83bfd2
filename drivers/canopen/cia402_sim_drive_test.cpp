// The simulated CiA 402 drive, driven frame by frame from a test "master" endpoint in
// simulated time.
#include "drivers/canopen/cia402_sim_drive.hpp"

#include <gtest/gtest.h>

#include "drivers/canopen/inproc_bus.hpp"

namespace att::drivers::canopen {
namespace {

using namespace std::chrono_literals;

class SimDriveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bus = InProcBus::create();
    ep = bus->endpoint("master", 4096);
    SimDriveParams p;
    p.node_id = 5;
    p.initial_position_counts = 1000;
    drive = std::make_unique<Cia402SimDrive>(bus->endpoint("drive"), p);
    drive->step(t);
  }
  void advance(hal::Duration d) {
    const hal::Time end = t + d;
    while (t < end) {
      t += 1ms;
      drive->step(t);
    }
  }
  std::vector<CanFrame> drain() {
    std::vector<CanFrame> out;
    CanFrame f;
    while (ep->receive(f, 0ms) == RxStatus::kOk) out.push_back(f);
    return out;
  }
  std::optional<SdoMessage> sdo(const CanFrame& req) {
    drain();
    ep->send(req);
    drive->step(t);
    for (const CanFrame& f : drain()) {
      if (f.id == 0x585) return parse_sdo(f);
    }
    return std::nullopt;
  }
  std::uint32_t write(std::uint16_t i, std::uint8_t s, std::uint32_t v, std::uint8_t size) {
    const auto m = sdo(make_sdo_download(5, i, s, v, size));
    if (!m) return 0xFFFFFFFF;
    return m->kind == SdoKind::kAbort ? m->value : 0;
  }
  std::uint32_t read(std::uint16_t i, std::uint8_t s) {
    const auto m = sdo(make_sdo_upload_request(5, i, s));
    EXPECT_TRUE(m && m->kind == SdoKind::kUploadResponse);
    return m ? m->value : 0;
  }
  void controlword(std::uint16_t cw) { ASSERT_EQ(write(kObjControlword, 0, cw, 2), 0u); }
  void enable() {
    controlword(kCwShutdown);
    controlword(kCwSwitchOn);
    controlword(kCwEnableOperation);
    ASSERT_EQ(drive->state(), State402::kOperationEnabled);
  }

  hal::Time t{};
  std::shared_ptr<InProcBus> bus;
  std::shared_ptr<CanTransport> ep;
  std::unique_ptr<Cia402SimDrive> drive;
};

TEST_F(SimDriveTest, BootsAndAnswersSdo) {
  // The boot-up went out before the master endpoint existed? No: endpoint first.
  EXPECT_EQ(read(kObjDeviceType, 0) & 0xFFFF, kDeviceTypeDrive);
  EXPECT_EQ(decode_statusword(static_cast<std::uint16_t>(read(kObjStatusword, 0))), State402::kSwitchOnDisabled);
  EXPECT_EQ(static_cast<std::int32_t>(read(kObjPositionActual, 0)), 1000);
  EXPECT_EQ(write(kObjHeartbeatProducer, 0, 20, 2), 0u);
  EXPECT_EQ(drive->heartbeat_ms(), 20);
}

TEST_F(SimDriveTest, SdoAborts) {
  EXPECT_EQ(write(0x2345, 0, 1, 4), kSdoAbortNoObject);
  EXPECT_EQ(write(kObjSoftwareLimits, 7, 1, 4), kSdoAbortNoSubindex);
  EXPECT_EQ(write(kObjStatusword, 0, 1, 2), kSdoAbortReadOnly);
  EXPECT_EQ(write(kObjControlword, 0, 1, 4), kSdoAbortLength);
  EXPECT_EQ(write(kObjModesOfOperation, 0, 3, 1), kSdoAbortValueRange);  // velocity mode unsupported
  EXPECT_EQ(write(kObjHomingMethod, 0, 1, 1), kSdoAbortValueRange);
  const auto m = sdo(make_sdo_upload_request(5, 0x2345, 0));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kAbort);
  EXPECT_EQ(m->value, kSdoAbortNoObject);
  // Garbage command specifier: abort "command not valid".
  CanFrame g = make_sdo_upload_request(5, 0x6041, 0);
  g.data[0] = 0xE0;
  const auto a = sdo(g);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->value, kSdoAbortCommand);
  // Other nodes' requests are ignored.
  EXPECT_FALSE(sdo(make_sdo_upload_request(6, 0x6041, 0)));
}

TEST_F(SimDriveTest, PdoRemappingRules) {
  // Mapping may not change while the PDO is valid.
  EXPECT_EQ(write(kObjTpdoMap, 0, 0, 1), kSdoAbortDeviceState);
  EXPECT_EQ(write(kObjTpdoComm, 1, kCobIdDisabled | 0x185, 4), 0u);
  EXPECT_EQ(write(kObjTpdoMap, 0, 0, 1), 0u);
  EXPECT_EQ(write(kObjTpdoMap, 1, pdo_map_entry(kObjStatusword, 0, 16), 4), 0u);
  EXPECT_EQ(write(kObjTpdoMap, 2, pdo_map_entry(kObjPositionActual, 0, 32), 4), 0u);
  EXPECT_EQ(write(kObjTpdoMap, 3, pdo_map_entry(kObjHomeOffset, 0, 32), 4), kSdoAbortNoMapping);  // not mappable
  EXPECT_EQ(write(kObjTpdoMap, 0, 2, 1), 0u);
  EXPECT_EQ(write(kObjTpdoComm, 2, 1, 1), 0u);
  EXPECT_EQ(write(kObjTpdoComm, 2, 250, 1), kSdoAbortValueRange);
  EXPECT_EQ(write(kObjTpdoComm, 1, 0x185, 4), 0u);
  // PDOs only in operational.
  ep->send(make_sync());
  drive->step(t);
  for (const CanFrame& f : drain()) EXPECT_NE(f.id, 0x185u);
  ep->send(make_nmt(NmtCommand::kStart, 5));
  drive->step(t);
  drain();
  ep->send(make_sync());
  drive->step(t);
  bool got = false;
  for (const CanFrame& f : drain()) {
    if (f.id != 0x185) continue;
    got = true;
    const auto v = unpack_pdo(f, {{kObjStatusword, 0, 16}, {kObjPositionActual, 0, 32}});
    ASSERT_TRUE(v);
    EXPECT_EQ(static_cast<std::int32_t>((*v)[1]), 1000);
  }
  EXPECT_TRUE(got);
}

TEST_F(SimDriveTest, HeartbeatProducerAndNmt) {
  write(kObjHeartbeatProducer, 0, 10, 2);
  drain();
  advance(100ms);
  int hb = 0;
  for (const CanFrame& f : drain()) {
    const auto h = parse_heartbeat(f);
    if (h && h->node == 5) {
      ++hb;
      EXPECT_EQ(h->state, NmtState::kPreOperational);
    }
  }
  EXPECT_GE(hb, 9);
  EXPECT_LE(hb, 11);
  ep->send(make_nmt(NmtCommand::kResetNode, 0));  // broadcast
  drive->step(t);
  const auto after = drain();
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(after.front(), make_heartbeat(5, NmtState::kBootUp));
  EXPECT_EQ(drive->heartbeat_ms(), 0);  // comm parameters back to defaults
}

TEST_F(SimDriveTest, StateMachineWalkAndFaultReset) {
  enable();
  EXPECT_EQ(decode_statusword(drive->statusword()), State402::kOperationEnabled);
  controlword(kCwQuickStop);
  EXPECT_EQ(drive->state(), State402::kQuickStopActive);
  controlword(kCwEnableOperation);
  EXPECT_EQ(drive->state(), State402::kOperationEnabled);
  drain();
  drive->inject_fault(0x7300);
  EXPECT_EQ(drive->state(), State402::kFault);
  bool emcy = false;
  for (const CanFrame& f : drain()) {
    const auto e = parse_emcy(f);
    if (e) {
      emcy = true;
      EXPECT_EQ(e->code, 0x7300);
      EXPECT_EQ(e->error_register & 1, 1);
    }
  }
  EXPECT_TRUE(emcy);
  EXPECT_EQ(read(kObjErrorCode, 0), 0x7300u);
  controlword(kCwEnableOperation);  // ignored in fault
  EXPECT_EQ(drive->state(), State402::kFault);
  controlword(kCwFaultReset);
  EXPECT_EQ(drive->state(), State402::kSwitchOnDisabled);
  EXPECT_EQ(read(kObjErrorCode, 0), 0u);
  drive->set_sticky_fault(true);
  enable();
  drive->inject_fault(0x2310);
  controlword(0);
  controlword(kCwFaultReset);
  EXPECT_EQ(drive->state(), State402::kFault);
}

TEST_F(SimDriveTest, HomingCurrentPositionIsHome) {
  enable();
  ASSERT_EQ(write(kObjModesOfOperation, 0, kModeHoming, 1), 0u);
  ASSERT_EQ(write(kObjHomeOffset, 0, static_cast<std::uint32_t>(-500), 4), 0u);
  controlword(kCwEnableOperation | kCwNewSetPoint);
  EXPECT_TRUE(drive->homed());
  EXPECT_EQ(drive->position_counts(), -500);
  const auto sw = static_cast<std::uint16_t>(read(kObjStatusword, 0));
  EXPECT_TRUE(sw & kSwSetPointAck);
  EXPECT_TRUE(sw & kSwTargetReached);
  EXPECT_EQ(static_cast<std::int8_t>(read(kObjModesDisplay, 0)), kModeHoming);
}

TEST_F(SimDriveTest, ProfilePositionTrapezoid) {
  enable();
  write(kObjModesOfOperation, 0, kModeProfilePosition, 1);
  write(kObjProfileVelocity, 0, 10000, 4);
  write(kObjProfileAcceleration, 0, 50000, 4);
  write(kObjProfileDeceleration, 0, 50000, 4);
  write(kObjTargetPosition, 0, 6000, 4);
  controlword(kCwEnableOperation | kCwNewSetPoint);
  EXPECT_TRUE(drive->statusword() & kSwSetPointAck);
  controlword(kCwEnableOperation);
  EXPECT_FALSE(drive->statusword() & kSwSetPointAck);
  // 5000 counts at 10000 c/s with 0.2 s ramps: 0.7 s.
  advance(300ms);
  EXPECT_GT(drive->position_counts(), 1000);
  EXPECT_LT(drive->position_counts(), 6000);
  EXPECT_FALSE(drive->statusword() & kSwTargetReached);
  advance(600ms);
  EXPECT_EQ(drive->position_counts(), 6000);
  EXPECT_TRUE(drive->statusword() & kSwTargetReached);
  EXPECT_LE(drive->peak_velocity_counts_s(), 10000.0 + 1e-6);
  EXPECT_GT(drive->peak_velocity_counts_s(), 9000.0);
  // Software limits clamp the target (internal limit bit).
  write(kObjSoftwareLimits, 1, static_cast<std::uint32_t>(-2000), 4);
  write(kObjSoftwareLimits, 2, 7000, 4);
  write(kObjTargetPosition, 0, 900000, 4);
  controlword(kCwEnableOperation | kCwNewSetPoint | kCwChangeImmediately);
  controlword(kCwEnableOperation);
  EXPECT_TRUE(drive->statusword() & kSwInternalLimit);
  advance(1s);
  EXPECT_EQ(drive->position_counts(), 7000);
  // Relative move.
  write(kObjTargetPosition, 0, static_cast<std::uint32_t>(-1000), 4);
  controlword(kCwEnableOperation | kCwNewSetPoint | kCwRelative);
  controlword(kCwEnableOperation);
  advance(1s);
  EXPECT_EQ(drive->position_counts(), 6000);
}

TEST_F(SimDriveTest, RpdoDrivesTheDrive) {
  ep->send(make_nmt(NmtCommand::kStart, 5));
  drive->step(t);
  // Default RPDO1 = controlword only, event-driven (type 255).
  const auto f = pack_pdo(0x205, {{kObjControlword, 0, 16}}, {kCwShutdown});
  ASSERT_TRUE(f);
  ep->send(*f);
  drive->step(t);
  EXPECT_EQ(drive->state(), State402::kReadyToSwitchOn);
  // Default TPDO1 (statusword, type 255) went out on the change.
  bool got = false;
  for (const CanFrame& g : drain()) got = got || g.id == 0x185;
  EXPECT_TRUE(got);
}

TEST_F(SimDriveTest, SilentAndPowerCycle) {
  write(kObjHeartbeatProducer, 0, 10, 2);
  drive->set_silent(true);
  drain();
  advance(50ms);
  EXPECT_TRUE(drain().empty());
  EXPECT_FALSE(sdo(make_sdo_upload_request(5, 0x6041, 0)));
  drive->set_silent(false);
  enable();
  drive->nudge(250);  // the axis moved (unpowered)
  drive->power_cycle(t);
  EXPECT_EQ(drive->position_counts(), 0);  // incremental encoder restarts at 0
  EXPECT_FALSE(drive->homed());
  EXPECT_EQ(drive->state(), State402::kSwitchOnDisabled);
  const auto frames = drain();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front(), make_heartbeat(5, NmtState::kBootUp));
}

TEST_F(SimDriveTest, HeartbeatConsumerStopsTheAxisWhenTheMasterGoesQuiet) {
  ASSERT_EQ(write(kObjHeartbeatConsumer, 1, (127u << 16) | 100u, 4), 0u);
  enable();
  write(kObjModesOfOperation, 0, kModeProfilePosition, 1);
  write(kObjTargetPosition, 0, 50000, 4);
  controlword(kCwEnableOperation | kCwNewSetPoint);
  advance(300ms);  // not armed yet: no master heartbeat seen, keeps moving
  EXPECT_EQ(drive->state(), State402::kOperationEnabled);
  for (int i = 0; i < 5; ++i) {
    ep->send(make_heartbeat(127, NmtState::kOperational));
    advance(50ms);
  }
  EXPECT_EQ(drive->state(), State402::kOperationEnabled);
  EXPECT_GT(std::abs(drive->velocity_counts_s()), 0.0);
  drain();
  advance(200ms);  // master silent > 100 ms
  EXPECT_EQ(drive->state(), State402::kFault);
  EXPECT_EQ(drive->velocity_counts_s(), 0.0);
  bool emcy = false;
  for (const CanFrame& f : drain()) {
    const auto e = parse_emcy(f);
    emcy = emcy || (e && e->code == kEmcyHeartbeatError);
  }
  EXPECT_TRUE(emcy);
}

}  // namespace
}  // namespace att::drivers::canopen
