// Byte fixtures for the CANopen / CiA 402 wire format (CiA 301 pre-defined connection
// set, expedited SDO), including garbage that must be rejected.
#include "drivers/canopen/protocol.hpp"

#include <gtest/gtest.h>

#include <initializer_list>

namespace att::drivers::canopen {
namespace {

CanFrame F(std::uint32_t id, std::initializer_list<int> bytes) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  return f;
}

TEST(CanopenProtocol, NmtFixtures) {
  EXPECT_EQ(make_nmt(NmtCommand::kResetNode, 0), F(0x000, {0x81, 0x00}));
  EXPECT_EQ(make_nmt(NmtCommand::kStart, 3), F(0x000, {0x01, 0x03}));
  const auto m = parse_nmt(F(0x000, {0x80, 0x05}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, NmtCommand::kEnterPreOperational);
  EXPECT_EQ(m->node, 5);
  EXPECT_FALSE(parse_nmt(F(0x000, {0x03, 0x01})));  // unknown command
  EXPECT_FALSE(parse_nmt(F(0x000, {0x01})));        // short
  EXPECT_FALSE(parse_nmt(F(0x000, {0x01, 0x80})));  // node 128
  EXPECT_FALSE(parse_nmt(F(0x001, {0x01, 0x01})));  // wrong id
}

TEST(CanopenProtocol, HeartbeatAndBootUp) {
  EXPECT_EQ(make_heartbeat(2, NmtState::kOperational), F(0x702, {0x05}));
  EXPECT_EQ(make_heartbeat(1, NmtState::kBootUp), F(0x701, {0x00}));
  auto hb = parse_heartbeat(F(0x77F, {0x7F}));
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->node, 0x7F);
  EXPECT_EQ(hb->state, NmtState::kPreOperational);
  hb = parse_heartbeat(F(0x703, {0x85}));  // node-guarding toggle bit set
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->state, NmtState::kOperational);
  EXPECT_FALSE(parse_heartbeat(F(0x703, {0x06})));        // unknown state
  EXPECT_FALSE(parse_heartbeat(F(0x703, {0x05, 0x00})));  // length
  EXPECT_FALSE(parse_heartbeat(F(0x700, {0x05})));        // node 0
  CanFrame rtr = F(0x703, {0x05});
  rtr.rtr = true;
  EXPECT_FALSE(parse_heartbeat(rtr));
}

TEST(CanopenProtocol, SyncFixtures) {
  EXPECT_EQ(make_sync(), F(0x080, {}));
  EXPECT_EQ(make_sync(7), F(0x080, {0x07}));
  EXPECT_TRUE(is_sync(F(0x080, {})));
  EXPECT_FALSE(is_sync(F(0x080, {1, 2})));
  EXPECT_EQ(classify(F(0x080, {})).function, CobFunction::kSync);
}

TEST(CanopenProtocol, EmcyFixtures) {
  Emergency e;
  e.node = 2;
  e.code = 0x8611;
  e.error_register = 0x01;
  e.manufacturer = {0xDE, 0xAD, 0xBE, 0xEF, 0x00};
  EXPECT_EQ(make_emcy(e), F(0x082, {0x11, 0x86, 0x01, 0xDE, 0xAD, 0xBE, 0xEF, 0x00}));
  const auto p = parse_emcy(F(0x083, {0x00, 0x73, 0x81, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->node, 3);
  EXPECT_EQ(p->code, 0x7300);
  EXPECT_EQ(p->error_register, 0x81);
  EXPECT_FALSE(parse_emcy(F(0x083, {0x00, 0x73})));  // short
  EXPECT_FALSE(parse_emcy(F(0x080, {0, 0, 0, 0, 0, 0, 0, 0})));  // that is SYNC
}

TEST(CanopenProtocol, SdoDownloadFixtures) {
  // protocols.md: "2F 60 60 00 06" = write 0x6060:0 = 6 (1 byte).
  EXPECT_EQ(make_sdo_download(1, 0x6060, 0, 6, 1), F(0x601, {0x2F, 0x60, 0x60, 0x00, 0x06, 0, 0, 0}));
  EXPECT_EQ(make_sdo_download(1, 0x6040, 0, 0x000F, 2), F(0x601, {0x2B, 0x40, 0x60, 0x00, 0x0F, 0x00, 0, 0}));
  EXPECT_EQ(make_sdo_download(4, 0x607A, 0, static_cast<std::uint32_t>(-1000), 4),
            F(0x604, {0x23, 0x7A, 0x60, 0x00, 0x18, 0xFC, 0xFF, 0xFF}));
  EXPECT_EQ(make_sdo_download(1, 0x1A00, 1, 0x60410010, 4), F(0x601, {0x23, 0x00, 0x1A, 0x01, 0x10, 0x00, 0x41, 0x60}));
  // Value wider than the size is truncated.
  EXPECT_EQ(make_sdo_download(1, 0x1017, 0, 0x12345, 2), F(0x601, {0x2B, 0x17, 0x10, 0x00, 0x45, 0x23, 0, 0}));
  auto m = parse_sdo(F(0x601, {0x27, 0x00, 0x20, 0x03, 0x11, 0x22, 0x33, 0x44}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kDownloadRequest);
  EXPECT_EQ(m->index, 0x2000);
  EXPECT_EQ(m->subindex, 3);
  EXPECT_EQ(m->size, 3);
  EXPECT_EQ(m->value, 0x332211u);  // 4th byte ignored
  m = parse_sdo(F(0x581, {0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kDownloadResponse);
  EXPECT_EQ(m->index, 0x6060);
}

TEST(CanopenProtocol, SdoUploadFixtures) {
  EXPECT_EQ(make_sdo_upload_request(1, 0x6041, 0), F(0x601, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}));
  // protocols.md: the drive answers "581 [8] 4B 41 60 00 37 02 00 00".
  auto m = parse_sdo(F(0x581, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0x00, 0x00}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kUploadResponse);
  EXPECT_EQ(m->index, 0x6041);
  EXPECT_EQ(m->size, 2);
  EXPECT_EQ(m->value, 0x0237u);
  EXPECT_EQ(decode_statusword(static_cast<std::uint16_t>(m->value)), State402::kOperationEnabled);
  EXPECT_EQ(make_sdo_upload_response(1, 0x6064, 0, 0x01020304, 4), F(0x581, {0x43, 0x64, 0x60, 0x00, 4, 3, 2, 1}));
  EXPECT_EQ(make_sdo_upload_response(1, 0x6061, 0, 1, 1), F(0x581, {0x4F, 0x61, 0x60, 0x00, 1, 0, 0, 0}));
  m = parse_sdo(F(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kUploadRequest);
  EXPECT_EQ(m->index, 0x1000);
  // Size not indicated (0x42): 4 bytes of data.
  m = parse_sdo(F(0x581, {0x42, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->size, 0);
  EXPECT_EQ(m->value, 0x00020192u);
}

TEST(CanopenProtocol, SdoAbortFixtures) {
  EXPECT_EQ(make_sdo_abort(1, 0x2000, 0, kSdoAbortNoObject, false),
            F(0x581, {0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06}));
  const auto m = parse_sdo(F(0x581, {0x80, 0x41, 0x60, 0x00, 0x02, 0x00, 0x01, 0x06}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kAbort);
  EXPECT_EQ(m->value, kSdoAbortReadOnly);
  EXPECT_STREQ(sdo_abort_text(kSdoAbortReadOnly), "attempt to write a read only object");
}

TEST(CanopenProtocol, SdoGarbageRejected) {
  EXPECT_FALSE(parse_sdo(F(0x601, {0x40, 0x41, 0x60})));                          // short
  EXPECT_FALSE(parse_sdo(F(0x601, {0x21, 0x00, 0x10, 0x00, 8, 0, 0, 0})));        // segmented download
  EXPECT_FALSE(parse_sdo(F(0x581, {0x41, 0x08, 0x10, 0x00, 20, 0, 0, 0})));       // segmented upload
  EXPECT_FALSE(parse_sdo(F(0x601, {0xC0, 0x00, 0x10, 0x00, 0, 0, 0, 0})));        // block transfer
  EXPECT_FALSE(parse_sdo(F(0x601, {0x60, 0x00, 0x10, 0x00, 0, 0, 0, 0})));        // response on request id
  EXPECT_FALSE(parse_sdo(F(0x581, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF})));
  EXPECT_FALSE(parse_sdo(F(0x181, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0})));        // a PDO
  CanFrame ext = F(0x601, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0});
  ext.extended = true;
  EXPECT_FALSE(parse_sdo(ext));
}

TEST(CanopenProtocol, ClassifyCobIds) {
  EXPECT_EQ(classify(F(0x000, {1, 0})).function, CobFunction::kNmt);
  EXPECT_EQ(classify(F(0x085, {})).function, CobFunction::kEmcy);
  EXPECT_EQ(classify(F(0x085, {})).node, 5);
  EXPECT_EQ(classify(F(0x181, {})).function, CobFunction::kTpdo);
  EXPECT_EQ(classify(F(0x481, {})).pdo, 4);
  EXPECT_EQ(classify(F(0x27F, {})).function, CobFunction::kRpdo);
  EXPECT_EQ(classify(F(0x27F, {})).node, 0x7F);
  EXPECT_EQ(classify(F(0x2FF, {})).function, CobFunction::kTpdo);  // TPDO2 of node 0x7F
  EXPECT_EQ(classify(F(0x2FF, {})).pdo, 2);
  EXPECT_EQ(classify(F(0x5A0, {})).function, CobFunction::kSdoTx);
  EXPECT_EQ(classify(F(0x620, {})).function, CobFunction::kSdoRx);
  EXPECT_EQ(classify(F(0x710, {})).function, CobFunction::kHeartbeat);
  EXPECT_EQ(classify(F(0x7E5, {})).function, CobFunction::kOther);  // LSS, not a heartbeat
  EXPECT_EQ(classify(F(0x100, {})).function, CobFunction::kOther);       // TIME
  EXPECT_EQ(classify(F(0x180, {})).function, CobFunction::kOther);       // node 0
}

TEST(CanopenProtocol, PdoPackUnpackFixtures) {
  const std::vector<PdoMapEntry> tpdo{decode_pdo_map_entry(0x60410010), decode_pdo_map_entry(0x60640020)};
  EXPECT_EQ(tpdo[0].index, 0x6041);
  EXPECT_EQ(tpdo[0].bits, 16);
  EXPECT_EQ(tpdo[1].index, 0x6064);
  const auto f = pack_pdo(0x181, tpdo, {0x1237, static_cast<std::uint32_t>(-2)});
  ASSERT_TRUE(f);
  EXPECT_EQ(*f, F(0x181, {0x37, 0x12, 0xFE, 0xFF, 0xFF, 0xFF}));
  const auto v = unpack_pdo(F(0x181, {0x37, 0x06, 0x10, 0x27, 0x00, 0x00}), tpdo);
  ASSERT_TRUE(v);
  EXPECT_EQ((*v)[0], 0x0637u);
  EXPECT_EQ(static_cast<std::int32_t>((*v)[1]), 10000);
  EXPECT_FALSE(unpack_pdo(F(0x181, {0x37, 0x06, 0x10}), tpdo));  // truncated
  const std::vector<PdoMapEntry> too_long{{0x6064, 0, 32}, {0x6064, 0, 32}, {0x6041, 0, 16}};
  EXPECT_FALSE(pack_pdo(0x181, too_long, {1, 2, 3}));
  EXPECT_FALSE(pack_pdo(0x181, {{0x6041, 0, 12}}, {1}));  // odd width
  EXPECT_EQ(pdo_map_entry(0x607A, 0, 32), 0x607A0020u);
}

TEST(CanopenProtocol, StatuswordDecoding) {
  EXPECT_EQ(decode_statusword(0x0000), State402::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0250), State402::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0231), State402::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0233), State402::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x0237), State402::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x1637), State402::kOperationEnabled);  // + target reached, ack
  EXPECT_EQ(decode_statusword(0x0217), State402::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x021F), State402::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0218), State402::kFault);
  EXPECT_EQ(decode_statusword(0x0208), State402::kFault);
  EXPECT_EQ(decode_statusword(0x0001), State402::kUnknown);
  for (State402 s : {State402::kNotReadyToSwitchOn, State402::kSwitchOnDisabled, State402::kReadyToSwitchOn,
                     State402::kSwitchedOn, State402::kOperationEnabled, State402::kQuickStopActive,
                     State402::kFaultReactionActive, State402::kFault}) {
    EXPECT_EQ(decode_statusword(statusword_bits(s)), s) << to_string(s);
  }
}

TEST(CanopenProtocol, ControlwordAndTransitions) {
  EXPECT_EQ(decode_controlword(0x0006, 0), Command402::kShutdown);
  EXPECT_EQ(decode_controlword(0x0007, 0), Command402::kSwitchOn);
  EXPECT_EQ(decode_controlword(0x000F, 0), Command402::kEnableOperation);
  EXPECT_EQ(decode_controlword(0x001F, 0x000F), Command402::kEnableOperation);  // + new set-point
  EXPECT_EQ(decode_controlword(0x0000, 0), Command402::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x0002, 0), Command402::kQuickStop);
  EXPECT_EQ(decode_controlword(0x0080, 0x0000), Command402::kFaultReset);
  EXPECT_EQ(decode_controlword(0x0080, 0x0080), Command402::kNone);  // no edge
  // The walk to operation enabled, as a master drives it.
  State402 s = State402::kSwitchOnDisabled;
  int steps = 0;
  while (s != State402::kOperationEnabled && steps < 5) {
    s = next_state(s, decode_controlword(controlword_towards_enabled(s), 0));
    ++steps;
  }
  EXPECT_EQ(s, State402::kOperationEnabled);
  EXPECT_EQ(steps, 3);
  EXPECT_EQ(next_state(State402::kOperationEnabled, Command402::kQuickStop), State402::kQuickStopActive);
  EXPECT_EQ(next_state(State402::kQuickStopActive, Command402::kEnableOperation), State402::kOperationEnabled);
  EXPECT_EQ(next_state(State402::kFault, Command402::kEnableOperation), State402::kFault);
  EXPECT_EQ(next_state(State402::kFault, Command402::kFaultReset), State402::kSwitchOnDisabled);
  EXPECT_EQ(next_state(State402::kOperationEnabled, Command402::kShutdown), State402::kReadyToSwitchOn);
}

TEST(CanopenProtocol, ErrorFrames) {
  const ErrorFrameInfo off = decode_error_frame(make_error_frame(BusState::kBusOff));
  EXPECT_TRUE(off.bus_off);
  EXPECT_EQ(next_bus_state(BusState::kErrorActive, off), BusState::kBusOff);
  const ErrorFrameInfo back = decode_error_frame(make_error_frame(BusState::kErrorActive));
  EXPECT_TRUE(back.restarted);
  EXPECT_EQ(next_bus_state(BusState::kBusOff, back), BusState::kErrorActive);
  const ErrorFrameInfo pas = decode_error_frame(make_error_frame(BusState::kErrorPassive));
  EXPECT_TRUE(pas.passive);
  EXPECT_EQ(pas.tx_error_count, 128);
  EXPECT_EQ(next_bus_state(BusState::kErrorActive, pas), BusState::kErrorPassive);
  // A data frame is not an error frame.
  EXPECT_FALSE(decode_error_frame(F(0x040, {0, 0, 0, 0, 0, 0, 0, 0})).bus_off);
  EXPECT_EQ(to_string(F(0x601, {0x40, 0x41, 0x60, 0, 0, 0, 0, 0})), "601 [8] 40 41 60 00 00 00 00 00");
}

}  // namespace
}  // namespace att::drivers::canopen
