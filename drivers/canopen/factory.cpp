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

FakeCanopenJointBus::FakeCanopenJointBus(CanopenParams params) : bus_(InProcBus::create()) {
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    drives_[j] = std::make_unique<Cia402SimDrive>(bus_->endpoint(std::string(hal::kJointNames[j])),
                                                  sim_drive_params_for(params.joints[j]));
  }
  master_ = std::make_unique<CanopenMaster>(std::move(params), bus_->endpoint("master", 1024));
}

FakeCanopenJointBus::~FakeCanopenJointBus() { stop(); }

void FakeCanopenJointBus::start() {
  // The simulated drives stand in for hardware: with a real-time master they run just
  // below it, so a preempted drive thread holding the bus lock cannot delay the SYNC
  // (priority inversion on the in-process bus's mutex).
  const int prio = master_->params().rt_priority;
  for (auto& d : drives_) d->start(std::chrono::milliseconds(1), prio > 1 ? prio - 1 : prio);
  master_->start();
}

void FakeCanopenJointBus::stop() {
  master_->stop();
  for (auto& d : drives_) d->stop();
}

std::unique_ptr<FakeCanopenJointBus> make_fake_canopen_joint_bus(config::Reader& params,
                                                                 const hal::RobotGeometry& geometry) {
  return std::make_unique<FakeCanopenJointBus>(read_params(params, geometry));
}

std::unique_ptr<FakeCanopenJointBus> make_fake_canopen_joint_bus(const hal::RobotGeometry& geometry) {
  CanopenParams p;
  apply_geometry(p, geometry);
  return std::make_unique<FakeCanopenJointBus>(std::move(p));
}

}  // namespace att::drivers::canopen
