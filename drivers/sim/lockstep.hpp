#pragma once
// Lockstep simulation for the evaluation tools: one thread steps simulated time from
// sensor event to sensor event (low laser, high laser 40 Hz, ToF 30 Hz, colour 30 Hz,
// odometry and joint states), renders each sample and hands it to a visitor, as fast
// as the CPU allows. Deterministic: the same World (scenario + seed) and the same
// visitor behaviour give the same samples bit for bit.
//
// Event order: by time; ties in the order joints, odometry, laser low, laser high, ToF,
// colour. Sample k of a sensor shows simulated time phase + k / rate (phases as the
// real-time devices' defaults). The head (SimHead) is stepped to each event's time
// before the event; visitors command it through head() (commands act from the next
// event on), and images are rendered with the head pose at their own timestamp.
// Stamps: world.stamp_at(s), i.e. hal::Time(t0) + s (t0 = 0 unless set).
// Not thread-safe; one Lockstep per thread (the World may be shared).
#include <cstdint>

#include "drivers/sim/head.hpp"
#include "drivers/sim/world.hpp"

namespace att::sim {

struct LockstepOptions {
  double duration_s = -1;  ///< < 0: the scenario's duration
  bool laser_low = true, laser_high = true, tof = true, colour = true, odometry = true, joints = true;
  double odometry_rate_hz = 50.0;
  double joints_rate_hz = 100.0;
};

class LockstepVisitor {
 public:
  virtual ~LockstepVisitor() = default;
  virtual void on_laser(int /*which*/, const hal::LaserScan& /*scan*/) {}
  virtual void on_tof(const hal::TofFrame& /*frame*/) {}
  virtual void on_colour(const hal::ColourImage& /*image*/) {}
  virtual void on_odometry(const hal::Odometry& /*odom*/) {}
  virtual void on_joints(const hal::JointStates& /*joints*/) {}
  /// Called before each event; return false to stop the run.
  virtual bool keep_running(hal::Time /*t*/) { return true; }
};

class Lockstep {
 public:
  Lockstep(const World& world, LockstepOptions options = {});
  /// Runs until the duration or until the visitor stops it. Returns the number of
  /// sensor events delivered. May be called again to continue from where it stopped
  /// (with a longer duration via set_duration).
  std::uint64_t run(LockstepVisitor& visitor);
  void set_duration(double s) { opt_.duration_s = s; }
  SimHead& head() { return head_; }
  /// Simulated seconds of the last event.
  double now_s() const { return now_s_; }

 private:
  enum Stream { kJoints, kOdom, kLow, kHigh, kTof, kColour, kStreams };
  const World& world_;
  LockstepOptions opt_;
  SimHead head_;
  double now_s_ = 0;
  std::uint64_t k_[kStreams] = {};
  hal::LaserScan scan_;
  hal::TofFrame tof_;
  hal::ColourImage colour_;
};

}  // namespace att::sim
