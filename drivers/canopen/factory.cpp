#include "drivers/canopen/factory.hpp"

#include <cmath>

#include "config/bind/canopen.hpp"

namespace att::drivers::canopen {

namespace {
CanopenParams read_params(config::Reader& r, const hal::RobotGeometry& g) {
  CanopenParams p;
  apply_geometry(p, g);
  config::read(r, p);
  return p;
}
}  // namespace

std::unique_ptr<hal::JointBus> make_canopen_joint_bus(config::Reader& params, const hal::RobotGeometry& geometry,
                                                      std::shared_ptr<CanTransport> transport) {
  return std::make_unique<CanopenMaster>(read_params(params, geometry), std::move(transport));
}

std::unique_ptr<hal::JointBus> make_canopen_joint_bus(config::Reader& params, const hal::RobotGeometry& geometry,
                                                      const std::function<std::shared_ptr<CanTransport>()>& open) {
  auto p = read_params(params, geometry);
  return std::make_unique<CanopenMaster>(std::move(p), open());
}

std::unique_ptr<hal::JointBus> make_canopen_joint_bus(config::Reader& params, std::shared_ptr<CanTransport> transport) {
  return make_canopen_joint_bus(params, hal::RobotGeometry(), std::move(transport));
}

SimDriveParams sim_drive_params_for(const CanopenJointParams& j) {
  SimDriveParams s;
  s.node_id = static_cast<std::uint8_t>(j.node_id);
  const double cpr = std::abs(j.counts_per_rad);
  // The drive's own maxima are 1.5x the joint's: the master's settings are the limit.
  s.max_velocity_counts_s = 1.5 * j.max_velocity_rad_s * cpr;
  s.max_acceleration_counts_s2 = 1.5 * j.max_acceleration_rad_s2 * cpr;
  s.quick_stop_decel_counts_s2 = 3.0 * j.max_acceleration_rad_s2 * cpr;
  s.default_profile_velocity = static_cast<std::uint32_t>(0.5 * j.max_velocity_rad_s * cpr);
  s.default_profile_acceleration = static_cast<std::uint32_t>(0.5 * j.max_acceleration_rad_s2 * cpr);
  s.initial_position_counts = 12345;  // an arbitrary encoder reading: homing must fix it
  return s;
}

SimFault read_sim_fault(config::Reader& params) {
  SimFault f;
  if (!params.has("sim_fault")) return f;
  config::Reader r = params.child("sim_fault", "scripted fault of the simulated drives (fault campaign)");
  const std::string k = r.get_string("kind", "bus_off", "bus_off, heartbeat_loss, emcy, reboot, sdo_timeout, silent",
                                     {"bus_off", "heartbeat_loss", "emcy", "reboot", "sdo_timeout", "silent"});
  f.kind = k == "bus_off"          ? SimFault::Kind::kBusOff
           : k == "heartbeat_loss" ? SimFault::Kind::kHeartbeatLoss
           : k == "emcy"           ? SimFault::Kind::kEmcy
           : k == "reboot"         ? SimFault::Kind::kReboot
           : k == "sdo_timeout"    ? SimFault::Kind::kSdoTimeout
                                   : SimFault::Kind::kSilent;
  const std::string j = r.get_string("joint", "neck_pan", "the drive at fault", {"torso_yaw", "neck_pan", "neck_tilt"});
  for (std::size_t i = 0; i < hal::kJointCount; ++i) {
    if (j == hal::kJointNames[i]) f.joint = i;
  }
  f.start_s = r.get_double("start_s", 5.0, 0.0, 1e6, "s", "when the fault begins");
  f.duration_s = r.get_double("duration_s", 2.0, 0.0, 1e6, "s", "how long it lasts");
  r.finish();
  return f;
}

FakeCanopenJointBus::FakeCanopenJointBus(CanopenParams params, SimFault fault, std::function<double()> now_s)
    : bus_(InProcBus::create()), fault_(fault), now_s_(std::move(now_s)) {
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    drives_[j] = std::make_unique<Cia402SimDrive>(bus_->endpoint(std::string(hal::kJointNames[j])),
                                                  sim_drive_params_for(params.joints[j]));
  }
  master_ = std::make_unique<CanopenMaster>(std::move(params), bus_->endpoint("master", 1024));
  if (fault_.kind != SimFault::Kind::kNone) master_->set_cycle_hook([this](hal::Time now) { fault_step(now); });
}

void FakeCanopenJointBus::fault_step(hal::Time now) {
  if (fault_phase_ == 2) return;
  const double t = now_s_();
  using K = SimFault::Kind;
  Cia402SimDrive& d = *drives_[fault_.joint];
  const std::uint32_t node = d.node_id();
  if (fault_phase_ == 0 && t >= fault_.start_s) {
    fault_phase_ = 1;
    switch (fault_.kind) {
      case K::kBusOff: bus_->set_bus_off(true); break;
      case K::kHeartbeatLoss:
        bus_->set_drop_filter([node](const CanFrame& f) { return f.id == 0x700 + node; });
        break;
      case K::kEmcy:
        d.set_sticky_fault(true);
        d.inject_fault(0x7300);
        break;
      case K::kReboot:
      case K::kSilent: d.set_silent(true); break;
      case K::kSdoTimeout:
        bus_->set_drop_filter([node](const CanFrame& f) { return f.id == 0x580 + node; });
        d.power_cycle(now);
        break;
      case K::kNone: break;
    }
  } else if (fault_phase_ == 1 && t >= fault_.start_s + fault_.duration_s) {
    fault_phase_ = 2;
    switch (fault_.kind) {
      case K::kBusOff: bus_->set_bus_off(false); break;
      case K::kHeartbeatLoss:
      case K::kSdoTimeout: bus_->set_drop_filter({}); break;
      case K::kEmcy: d.set_sticky_fault(false); break;
      case K::kReboot:
        d.set_silent(false);
        d.power_cycle(now);
        break;
      case K::kSilent: d.set_silent(false); break;
      case K::kNone: break;
    }
  }
}

FakeCanopenJointBus::~FakeCanopenJointBus() { stop(); }

void FakeCanopenJointBus::start() {
  // The simulated drives stand in for hardware: with a real-time master they run just
  // below it, so a preempted drive thread holding the bus lock cannot delay the SYNC
  // (priority inversion on the in-process bus's mutex).
  const int prio = master_->params().rt_priority;
  for (auto& d : drives_) d->start(std::chrono::milliseconds(1), prio > 1 ? prio - 1 : prio);
  if (!now_s_) {
    const hal::Time t0 = hal::Clock::now();
    now_s_ = [t0] { return hal::to_seconds(hal::Clock::now() - t0); };
  }
  master_->start();
}

void FakeCanopenJointBus::stop() {
  master_->stop();
  for (auto& d : drives_) d->stop();
}

std::unique_ptr<FakeCanopenJointBus> make_fake_canopen_joint_bus(config::Reader& params,
                                                                 const hal::RobotGeometry& geometry,
                                                                 std::function<double()> now_s) {
  const SimFault fault = read_sim_fault(params);
  return std::make_unique<FakeCanopenJointBus>(read_params(params, geometry), fault, std::move(now_s));
}

std::unique_ptr<FakeCanopenJointBus> make_fake_canopen_joint_bus(const hal::RobotGeometry& geometry) {
  CanopenParams p;
  apply_geometry(p, geometry);
  return std::make_unique<FakeCanopenJointBus>(std::move(p));
}

}  // namespace att::drivers::canopen
