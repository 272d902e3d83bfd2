#include "drivers/registry.hpp"

#include <atomic>
#include <cmath>
#include <thread>

#ifdef ATT_HAVE_SIM
#include "drivers/sim/devices.hpp"
#include "drivers/sim/world.hpp"
#include "hal/geometry.hpp"
#endif
#ifdef ATT_HAVE_CANOPEN
#include "drivers/canopen/factory.hpp"
#endif
#ifdef ATT_HAVE_HOKUYO
#include "drivers/hokuyo/factory.hpp"
#endif
#ifdef ATT_HAVE_CAMERA
#include "drivers/camera/factory.hpp"
#endif
#ifdef ATT_HAVE_TOF
#include "drivers/tof/factory.hpp"
#endif
#ifdef ATT_HAVE_ROS2IN
#include "drivers/ros2in/ros2in.hpp"
#endif
#ifdef ATT_HAVE_REPLAY
#include "drivers/replay/mcap_driver.hpp"
#include "drivers/replay/replay_driver.hpp"
#endif

namespace att::drivers {

namespace {

// ------------------------------------------------------------------ fakes ----
// Minimal generators of well-formed samples at a fixed rate. They exist to test the
// daemon's plumbing (queues, health, faults) without the simulated world.

enum class Fault { kNone, kOff, kStuck, kIntermittent };

struct FakeCommon {
  double rate_hz = 30;
  Fault fault = Fault::kNone;
  std::string frame;
  hal::HealthCell health;
  std::atomic<std::uint64_t> samples{0}, errors{0};
  std::atomic<bool> running{false};
  hal::Time next{};
  std::uint64_t seq = 0;

  void read_params(config::Reader& r, double default_rate, const std::string& role) {
    rate_hz = r.get_double("rate_hz", default_rate, 0.1, 1000, "Hz", "sample rate of the fake " + role);
    const std::string f = r.get_string("fault", "none",
                                       "injected fault: none, off (every read fails), stuck (no samples), "
                                       "intermittent (fails 1 s in every 4 s)",
                                       {"none", "off", "stuck", "intermittent"});
    fault = f == "off" ? Fault::kOff : f == "stuck" ? Fault::kStuck : f == "intermittent" ? Fault::kIntermittent
                                                                                          : Fault::kNone;
    frame = r.get_string("frame_id", role, "frame id stamped on samples");
    r.finish();
  }
  void start() {
    running = true;
    next = hal::Clock::now();
  }
  // Waits for the next sample time; returns the status the read should report.
  hal::ReadStatus wait(hal::Duration timeout, hal::Time& stamp) {
    const hal::Time now = hal::Clock::now();
    const hal::Time limit = now + timeout;
    if (!running) return hal::ReadStatus::kError;
    if (fault == Fault::kStuck) {
      std::this_thread::sleep_until(std::min(limit, now + std::chrono::milliseconds(50)));
      health.set(hal::HealthState::kDegraded, "no data (injected: stuck)");
      return hal::ReadStatus::kTimeout;
    }
    if (next > limit) {
      std::this_thread::sleep_until(limit);
      return hal::ReadStatus::kTimeout;
    }
    std::this_thread::sleep_until(next);
    stamp = next;
    next += std::chrono::duration_cast<hal::Duration>(std::chrono::duration<double>(1.0 / rate_hz));
    if (next < hal::Clock::now()) next = hal::Clock::now();
    const bool fail_now =
        fault == Fault::kOff ||
        (fault == Fault::kIntermittent && std::fmod(hal::to_seconds(stamp.time_since_epoch()), 4.0) < 1.0);
    if (fail_now) {
      errors.fetch_add(1);
      health.set(hal::HealthState::kFailed, fault == Fault::kOff ? "device off (injected)" : "read error (injected)");
      return hal::ReadStatus::kError;
    }
    health.set(hal::HealthState::kOk);
    samples.fetch_add(1);
    return hal::ReadStatus::kOk;
  }
  void header(hal::SampleHeader& h, hal::Time stamp) {
    h.stamp = stamp;
    h.frame_id = frame;
    h.seq = seq++;
  }
};

/// The read() every fake shares: wait for the next sample time (or the injected fault),
/// stamp the header, count; the concrete fake writes only its payload (fill()).
template <class Base, class Sample>
class FakeDevice : public Base {
 public:
  void start() override { c_.start(); }
  void stop() override { c_.running = false; }
  hal::Health health() const override { return c_.health.get(); }
  hal::DriverCounters counters() const override { return {c_.samples.load(), c_.errors.load(), 0}; }
  std::string driver_name() const override { return "fake"; }
  hal::ReadStatus read(Sample& out, hal::Duration timeout) final {
    hal::Time t;
    const auto st = c_.wait(timeout, t);
    if (st != hal::ReadStatus::kOk) return st;
    c_.header(out.header, t);
    fill(out, t);
    return st;
  }

 protected:
  /// The payload of one sample taken at t (the header is already filled).
  virtual void fill(Sample& out, hal::Time t) = 0;
  FakeCommon c_;
};

class FakeLaser final : public FakeDevice<hal::LaserScanner, hal::LaserScan> {
 public:
  FakeLaser(config::Reader& r, const std::string& role) { c_.read_params(r, 40, role); }

 protected:
  void fill(hal::LaserScan& out, hal::Time) override {
    constexpr int kBeams = 1081;  // UTM-30LX: 270 deg at 0.25 deg
    out.angle_min_rad = static_cast<float>(-135.0 * M_PI / 180.0);
    out.angle_increment_rad = static_cast<float>(0.25 * M_PI / 180.0);
    out.range_min_m = 0.023f;
    out.range_max_m = 30.f;
    out.time_increment_s = 1.f / 40.f / 1440.f;
    out.ranges_m.resize(kBeams);
    for (int i = 0; i < kBeams; ++i) {
      // a 6 m x 8 m room around the robot
      const double a = out.angle(static_cast<std::size_t>(i));
      const double rx = std::abs(std::cos(a)) > 1e-6 ? 4.0 / std::abs(std::cos(a)) : 1e9;
      const double ry = std::abs(std::sin(a)) > 1e-6 ? 3.0 / std::abs(std::sin(a)) : 1e9;
      out.ranges_m[static_cast<std::size_t>(i)] = static_cast<float>(std::min(rx, ry));
    }
    out.intensities.clear();
  }
};

class FakeTof final : public FakeDevice<hal::TofCamera, hal::TofFrame> {
 public:
  FakeTof(config::Reader& r, const std::string& role) { c_.read_params(r, 30, role); }

 protected:
  void fill(hal::TofFrame& out, hal::Time) override {
    out.intrinsics = hal::intrinsics_from_fov(176, 144, 43.6);
    out.depth_m.assign(176 * 144, 3.0f);  // a wall at 3 m
    out.amplitude.assign(176 * 144, 0.3f);
    out.amplitude_max = 1.f;
  }
};

class FakeColour final : public FakeDevice<hal::ColourCamera, hal::ColourImage> {
 public:
  FakeColour(config::Reader& r, const std::string& role) { c_.read_params(r, 30, role); }

 protected:
  void fill(hal::ColourImage& out, hal::Time) override {
    out.intrinsics = hal::intrinsics_from_fov(640, 480, 60.0);
    out.bgr.assign(640 * 480 * 3, 128);
  }
};

class FakeOdometry final : public FakeDevice<hal::OdometrySource, hal::Odometry> {
 public:
  FakeOdometry(config::Reader& r, const std::string& role) { c_.read_params(r, 50, role); }

 protected:
  void fill(hal::Odometry& out, hal::Time) override {
    out.x_m = out.y_m = out.yaw_rad = 0;
    out.vx_m_s = out.vy_m_s = out.wz_rad_s = 0;
  }
};

/// Joints that follow commands with the configured velocity limits (no dynamics).
class FakeJoints final : public FakeDevice<hal::JointBus, hal::JointStates> {
 public:
  FakeJoints(config::Reader& r, const std::string& role, const hal::RobotGeometry& g) : limits_(g.limits) {
    c_.read_params(r, 100, role);
  }
  void command(const hal::JointCommand& cmd) override { cmd_ = cmd; }

 protected:
  void fill(hal::JointStates& out, hal::Time t) override {
    const double dt = last_ == hal::Time{} ? 0.0 : hal::to_seconds(t - last_);
    last_ = t;
    for (std::size_t j = 0; j < hal::kJointCount; ++j) {
      const auto& l = limits_[j];
      double v = 0;
      if (!cmd_.hold) {
        const double target = std::clamp(cmd_.target_rad[j], l.min_rad, l.max_rad);
        const double vmax = cmd_.max_velocity_rad_s[j] > 0 ? std::min(cmd_.max_velocity_rad_s[j], l.max_velocity_rad_s)
                                                            : l.max_velocity_rad_s;
        const double err = target - q_[j];
        const double step = std::clamp(err, -vmax * dt, vmax * dt);
        q_[j] += step;
        v = dt > 0 ? step / dt : 0.0;
      }
      out.position_rad[j] = q_[j];
      out.velocity_rad_s[j] = v;
      out.valid[j] = true;
    }
  }

 private:
  std::array<hal::JointLimits, hal::kJointCount> limits_;
  hal::JointCommand cmd_{};
  std::array<double, hal::kJointCount> q_{};
  hal::Time last_{};
};

void register_fakes(Registry& reg, const std::string& name) {
  reg.add<hal::LaserScanner>(name, [](DriverContext&, const std::string& role, config::Reader& r) {
    return std::unique_ptr<hal::LaserScanner>(new FakeLaser(r, role));
  });
  reg.add<hal::TofCamera>(name, [](DriverContext&, const std::string& role, config::Reader& r) {
    return std::unique_ptr<hal::TofCamera>(new FakeTof(r, role));
  });
  reg.add<hal::ColourCamera>(name, [](DriverContext&, const std::string& role, config::Reader& r) {
    return std::unique_ptr<hal::ColourCamera>(new FakeColour(r, role));
  });
  reg.add<hal::OdometrySource>(name, [](DriverContext&, const std::string& role, config::Reader& r) {
    return std::unique_ptr<hal::OdometrySource>(new FakeOdometry(r, role));
  });
  reg.add<hal::JointBus>(name, [](DriverContext& ctx, const std::string& role, config::Reader& r) {
    return std::unique_ptr<hal::JointBus>(new FakeJoints(r, role, ctx.geometry));
  });
}

#ifdef ATT_HAVE_SIM
std::shared_ptr<const sim::World> world(DriverContext& ctx) {
  if (!ctx.world) {
    sim::Scenario scen = sim::load_scenario(ctx.scenario_path);
    scen.texture_dirs.insert(scen.texture_dirs.end(), ctx.object_texture_dirs.begin(), ctx.object_texture_dirs.end());
    config::Reader sr(ctx.sim_sensors, ctx.config_file, "sim.sensors");
    const sim::SensorProfiles profiles = sim::read_sensor_profiles(sr);
    ctx.scenario_duration_s = scen.duration_s;
    ctx.world = std::make_shared<sim::World>(std::move(scen), ctx.geometry, profiles);
    ctx.world_t0 = hal::Clock::now();
    ctx.world->set_t0(ctx.world_t0);
  }
  return ctx.world;
}

void register_sim(Registry& reg) {
  reg.add<hal::LaserScanner>("sim", [](DriverContext& ctx, const std::string& role, config::Reader& r) {
    return sim::make_sim_laser(world(ctx), role == "laser_high" ? 1 : 0, r);
  });
  reg.add<hal::TofCamera>("sim", [](DriverContext& ctx, const std::string&, config::Reader& r) {
    return sim::make_sim_tof(world(ctx), ctx.head_joints, r);
  });
  reg.add<hal::ColourCamera>("sim", [](DriverContext& ctx, const std::string&, config::Reader& r) {
    return sim::make_sim_colour(world(ctx), ctx.head_joints, r);
  });
  reg.add<hal::OdometrySource>("sim", [](DriverContext& ctx, const std::string&, config::Reader& r) {
    return sim::make_sim_odometry(world(ctx), r);
  });
}
#endif

}  // namespace

void register_builtin_drivers(Registry& reg) {
  register_fakes(reg, "fake");
#ifdef ATT_HAVE_SIM
  register_sim(reg);
#else
  // Without the simulated world `sim` is served by the fakes so the shipped
  // fake-hardware config still runs.
  register_fakes(reg, "sim");
#endif
#ifdef ATT_HAVE_HOKUYO
  reg.add<hal::LaserScanner>("hokuyo", [](DriverContext&, const std::string& role, config::Reader& r) {
    return hokuyo::make_hokuyo_laser(r, role);
  });
#endif
#ifdef ATT_HAVE_TOF
  reg.add<hal::TofCamera>("openni2", [](DriverContext&, const std::string& role, config::Reader& r) {
    return tof::make_openni2_tof(r, role);
  });
#endif
#ifdef ATT_HAVE_CAMERA
  reg.add<hal::ColourCamera>("v4l2", [](DriverContext&, const std::string& role, config::Reader& r) {
    return camera::make_v4l2_colour(r, role);
  });
  reg.add<hal::ColourCamera>("replay", [](DriverContext&, const std::string& role, config::Reader& r) {
    return camera::make_replay_colour(r, role);
  });
  reg.add<hal::TofCamera>("replay", [](DriverContext&, const std::string& role, config::Reader& r) {
    return camera::make_replay_tof(r, role);
  });
#endif
#ifdef ATT_HAVE_REPLAY
  reg.add<hal::LaserScanner>("replay", [](DriverContext&, const std::string&, config::Reader& r) {
    return replay::make_replay_laser_scanner(r);
  });
  reg.add<hal::OdometrySource>("replay", [](DriverContext&, const std::string&, config::Reader& r) {
    return replay::make_replay_odometry(r);
  });
  // MCAP files (ours or rosbag2's), every device class (drivers/replay/mcap_driver.hpp)
  reg.add<hal::LaserScanner>("mcap", [](DriverContext&, const std::string& role, config::Reader& r) {
    return replay::make_mcap_laser(r, role);
  });
  reg.add<hal::TofCamera>("mcap", [](DriverContext&, const std::string& role, config::Reader& r) {
    return replay::make_mcap_tof(r, role);
  });
  reg.add<hal::ColourCamera>("mcap", [](DriverContext&, const std::string& role, config::Reader& r) {
    return replay::make_mcap_colour(r, role);
  });
  reg.add<hal::OdometrySource>("mcap", [](DriverContext&, const std::string& role, config::Reader& r) {
    return replay::make_mcap_odometry(r, role);
  });
  reg.add<hal::JointBus>("mcap", [](DriverContext&, const std::string& role, config::Reader& r) {
    return replay::make_mcap_joints(r, role);
  });
#endif
#ifdef ATT_HAVE_ROS2IN
  reg.add<hal::LaserScanner>("ros2", [](DriverContext& ctx, const std::string& role, config::Reader& r) {
    return ros2in::make_laser(r, role, ctx.dds);
  });
  reg.add<hal::OdometrySource>("ros2", [](DriverContext& ctx, const std::string& role, config::Reader& r) {
    return ros2in::make_odometry(r, role, ctx.dds);
  });
  reg.add<hal::ColourCamera>("ros2", [](DriverContext& ctx, const std::string& role, config::Reader& r) {
    return ros2in::make_colour(r, role, ctx.dds);
  });
  reg.add<hal::TofCamera>("ros2", [](DriverContext& ctx, const std::string& role, config::Reader& r) {
    return ros2in::make_tof(r, role, ctx.dds);
  });
#endif
#ifdef ATT_HAVE_CANOPEN
  reg.add<hal::JointBus>("sim", [](DriverContext& ctx, const std::string&, config::Reader& r) {
    std::function<double()> now_s;  // sim_fault times on the simulated world's clock
#ifdef ATT_HAVE_SIM
    if (ctx.world) now_s = [w = ctx.world] { return w->sim_seconds(hal::Clock::now()); };
#endif
    return std::unique_ptr<hal::JointBus>(drivers::canopen::make_fake_canopen_joint_bus(r, ctx.geometry, now_s));
  });
  reg.add<hal::JointBus>("canopen-sim", [](DriverContext& ctx, const std::string&, config::Reader& r) {
    return std::unique_ptr<hal::JointBus>(drivers::canopen::make_fake_canopen_joint_bus(r, ctx.geometry));
  });
  reg.add<hal::JointBus>("canopen", [](DriverContext& ctx, const std::string&, config::Reader& r) {
    const std::string iface = r.get_string("interface", "can0", "SocketCAN interface of the head drives");
    return drivers::canopen::make_canopen_joint_bus(r, ctx.geometry,
                                                    [iface] { return drivers::canopen::make_socketcan(iface); });
  });
#endif
}

std::vector<std::string> builtin_driver_families() {
  std::vector<std::string> f{"fake"};
#ifdef ATT_HAVE_SIM
  f.push_back("sim");
#endif
#ifdef ATT_HAVE_CANOPEN
  f.push_back("canopen");
#endif
#ifdef ATT_HAVE_HOKUYO
  f.push_back("hokuyo");
#endif
#ifdef ATT_HAVE_TOF
  f.push_back("openni2");
#endif
#ifdef ATT_HAVE_CAMERA
  f.push_back("v4l2");
#endif
#ifdef ATT_HAVE_REPLAY
  f.push_back("replay");
#endif
#ifdef ATT_HAVE_ROS2IN
  f.push_back("ros2");
#endif
  return f;
}

}  // namespace att::drivers
