// libFuzzer harness: CAN frames into the CANopen master (drivers/canopen). The master
// and three simulated CiA 402 drives run on the in-process bus in stepped time, as in
// master_test; a third-party endpoint injects the input's frames (NMT, SDO, PDO, EMCY,
// heartbeats, anything) and the input's joint commands (NaN, inf, out of range), and
// every frame also goes through the pure protocol decoders. The drives and the bus are
// the rig, not code under test: built without coverage feedback (rig_ignorelist.txt).
//
// Input: one byte (bit 0: bring the drives up before the records), then records of 13 bytes: [steps 0..15 | flags] [id lo] [id hi] [dlc] [8 data]
// [command byte]; flags bit 4 = extended id, bit 5 = rtr, bit 6 = error frame, bit 7 =
// inject a joint command made from the data bytes instead of a frame.
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "drivers/canopen/cia402_sim_drive.hpp"
#include "drivers/canopen/factory.hpp"
#include "drivers/canopen/inproc_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/canopen/protocol.hpp"

using namespace att::drivers::canopen;
using namespace std::chrono_literals;
namespace hal = att::hal;

namespace {

void decode_all(const CanFrame& f) {
  (void)classify(f);
  (void)parse_nmt(f);
  (void)parse_heartbeat(f);
  (void)parse_emcy(f);
  (void)is_sync(f);
  if (auto sdo = parse_sdo(f)) (void)sdo_abort_text(sdo->value);
  static const std::vector<PdoMapEntry> map = {decode_pdo_map_entry(pdo_map_entry(0x6041, 0, 16)),
                                               decode_pdo_map_entry(pdo_map_entry(0x6064, 0, 32)),
                                               decode_pdo_map_entry(pdo_map_entry(0x6061, 0, 8))};
  (void)unpack_pdo(f, map);
  std::uint16_t sw = 0;
  std::memcpy(&sw, f.data.data(), sizeof sw);
  (void)to_string(decode_statusword(sw));
  (void)decode_controlword(sw, static_cast<std::uint16_t>(f.data[2] | (f.data[3] << 8)));
}

double odd_value(std::uint8_t b) {
  switch (b % 8) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return 1e9;
    default: return (static_cast<double>(b) - 128.0) / 32.0;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CanopenParams p;
  apply_geometry(p, hal::RobotGeometry());
  auto bus = InProcBus::create();
  std::unique_ptr<Cia402SimDrive> drives[hal::kJointCount];
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    drives[j] = std::make_unique<Cia402SimDrive>(bus->endpoint("d" + std::to_string(j)), sim_drive_params_for(p.joints[j]));
  }
  CanopenMaster master(p, bus->endpoint("master", 1024));
  auto intruder = bus->endpoint("fuzz", 4096);
  hal::Time t{};
  master.start_stepped(t);
  auto tick = [&] {
    t += 1ms;
    for (auto& d : drives) d->step(t);
    master.step(t);
    CanFrame seen;
    while (intruder->receive(seen, 0ms) == RxStatus::kOk) decode_all(seen);
  };
  if (size < 1) return 0;
  // the first byte: odd = let the master bring the drives up first (until all three
  // run: 130 ms; at most 300 ms), so the input meets a running bus; even = the input
  // takes part in the bring-up itself
  if (data[0] & 1) {
    for (int i = 0; i < 300 && !master.all_running(); ++i) tick();
  }
  constexpr std::size_t kRecord = 13;
  for (std::size_t at = 1; at + kRecord <= size && at < 1 + kRecord * 500; at += kRecord) {
    const std::uint8_t* r = data + at;
    const int steps = r[0] & 0x0f;
    if (r[0] & 0x80) {
      hal::JointCommand c;
      c.header.stamp = t;
      for (std::size_t j = 0; j < hal::kJointCount; ++j) {
        c.target_rad[j] = odd_value(r[4 + j]);
        c.max_velocity_rad_s[j] = odd_value(r[7 + j]);
      }
      c.hold = r[12] & 1;
      master.command(c);
    } else {
      CanFrame f;
      f.extended = r[0] & 0x10;
      f.rtr = r[0] & 0x20;
      f.error = r[0] & 0x40;
      f.id = static_cast<std::uint32_t>(r[1] | (r[2] << 8) | ((r[12] & 0x1f) << 16)) & (f.extended ? 0x1fffffffu : 0x7ffu);
      f.dlc = r[3] % 9;
      std::memcpy(f.data.data(), r + 4, 8);
      f.stamp = t;
      decode_all(f);
      (void)intruder->send(f);
    }
    for (int s = 0; s < steps; ++s) tick();
  }
  for (int i = 0; i < 20; ++i) tick();
  (void)master.health();
  (void)master.canopen_counters();
  master.stop();
  return 0;
}
