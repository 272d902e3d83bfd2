#pragma once
// Factories for the daemon's device registry.
//
// How the daemon uses them (config/attentiond.yaml, actuators section):
//   driver: canopen       real drives:
//       auto can = canopen::make_socketcan(params.interface);   // throws if no such iface
//       auto bus = canopen::make_canopen_joint_bus(section_reader, geometry, can);
//   driver: canopen-sim   fake mode (same master code, simulated CiA 402 drives on an
//                         in-process CAN bus):
//       auto bus = canopen::make_fake_canopen_joint_bus(section_reader, geometry);
// Then the usual hal::JointBus lifecycle: configure(), start(), command()/read() from
// the actuator thread, stop(). start() starts the master's own cycle thread (and, in
// fake mode, one thread per simulated drive); stop() joins them.
// `section_reader` is the config::Reader of the canopen section; the factory reads all
// keys (config/bind/canopen.hpp) and calls finish(). Joint limits come from `geometry`.
#include <array>
#include <memory>
#include <string>

#include <functional>

#include "config/src/reader.hpp"
#include "drivers/canopen/cia402_sim_drive.hpp"
#include "drivers/canopen/inproc_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/canopen/socketcan.hpp"
#include "hal/device.hpp"
#include "hal/geometry.hpp"

namespace att::drivers::canopen {

/// Real drives on a transport (SocketCAN, or any other CanTransport).
std::unique_ptr<hal::JointBus> make_canopen_joint_bus(config::Reader& params, const hal::RobotGeometry& geometry,
                                                      std::shared_ptr<CanTransport> transport);
/// As above, but the transport is opened only after the parameters are read and
/// validated, so a config error is reported as such even where the bus is absent.
std::unique_ptr<hal::JointBus> make_canopen_joint_bus(config::Reader& params, const hal::RobotGeometry& geometry,
                                                      const std::function<std::shared_ptr<CanTransport>()>& open);
/// As above with the default robot geometry's limits.
std::unique_ptr<hal::JointBus> make_canopen_joint_bus(config::Reader& params, std::shared_ptr<CanTransport> transport);

/// Simulated drive parameters matching a joint (its node-id and limits, with margin so
/// that the master's limits, not the drive's, are what is tested).
SimDriveParams sim_drive_params_for(const CanopenJointParams& joint);

/// One scripted fault of the fake actuator set (the fault campaign, tools/faults), from
/// the optional `sim_fault` map of the driver's section:
///   kind: bus_off | heartbeat_loss | emcy | reboot | sdo_timeout | silent
///   joint: torso_yaw | neck_pan | neck_tilt (not for bus_off); start_s; duration_s.
/// bus_off: the bus is off for duration_s. heartbeat_loss: the joint's heartbeats are
/// lost on the bus for duration_s (PDOs still flow). emcy: the drive faults with EMCY
/// 0x7300 and refuses fault resets for duration_s. reboot: the drive is off (silent) for
/// duration_s, then boots (encoder reset, not homed). sdo_timeout: the drive reboots at
/// start_s and its SDO answers are lost for duration_s. silent: no answers, no heartbeat
/// (a cut cable) for duration_s. Times are seconds of `now_s` (the simulated world's
/// clock in the daemon; else since start()).
struct SimFault {
  enum class Kind { kNone, kBusOff, kHeartbeatLoss, kEmcy, kReboot, kSdoTimeout, kSilent };
  Kind kind = Kind::kNone;
  std::size_t joint = 1;
  double start_s = 0, duration_s = 1;
};
/// Reads the `sim_fault` map if the section has one (else kind kNone).
SimFault read_sim_fault(config::Reader& params);

/// The fake actuator set: in-process bus + three simulated CiA 402 drives + the master.
/// It is a hal::JointBus; the drives are reachable for fault injection.
class FakeCanopenJointBus final : public hal::JointBus {
 public:
  FakeCanopenJointBus(CanopenParams params, SimFault fault = {}, std::function<double()> now_s = {});
  ~FakeCanopenJointBus() override;
  void configure() override { master_->configure(); }
  void start() override;
  void stop() override;
  hal::Health health() const override { return master_->health(); }
  hal::DriverCounters counters() const override { return master_->counters(); }
  std::string driver_name() const override { return "canopen-sim"; }
  void command(const hal::JointCommand& cmd) override { master_->command(cmd); }
  hal::ReadStatus read(hal::JointStates& out, hal::Duration timeout) override { return master_->read(out, timeout); }
  int rearm() override { return master_->rearm(); }

  CanopenMaster& master() { return *master_; }
  Cia402SimDrive& drive(std::size_t joint) { return *drives_.at(joint); }
  InProcBus& bus() { return *bus_; }
  /// A new endpoint on the same bus (e.g. a sniffer for benchmarks / candump-like logs).
  std::shared_ptr<CanTransport> tap(const std::string& name) { return bus_->endpoint(name, 4096); }

 private:
  std::shared_ptr<InProcBus> bus_;
  std::array<std::unique_ptr<Cia402SimDrive>, hal::kJointCount> drives_;
  std::unique_ptr<CanopenMaster> master_;
  SimFault fault_;
  std::function<double()> now_s_;
  int fault_phase_ = 0;  ///< 0 before, 1 during, 2 after (cycle thread)
  void fault_step(hal::Time now);
};

/// now_s: the clock of sim_fault's times (empty: seconds since start()).
std::unique_ptr<FakeCanopenJointBus> make_fake_canopen_joint_bus(config::Reader& params,
                                                                 const hal::RobotGeometry& geometry,
                                                                 std::function<double()> now_s = {});
/// Without config (defaults + geometry limits), for tools and tests.
std::unique_ptr<FakeCanopenJointBus> make_fake_canopen_joint_bus(const hal::RobotGeometry& geometry);

}  // namespace att::drivers::canopen
