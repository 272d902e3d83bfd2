#include "drivers/sim/devices.hpp"

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "drivers/sim/rng.hpp"

namespace att::sim {

bool FailureSpec::active(double s) const {
  if (mode == Mode::kNone || s < start_s) return false;
  return duration_s <= 0 || s < start_s + duration_s;
}

FailureSpec read_failure(config::Reader& r) {
  FailureSpec f;
  const std::string m = r.get_string("mode", "none", "injected failure (STYLE.md practice 5)",
                                     {"none", "off", "stuck", "garbage", "truncated", "late", "intermittent"});
  using M = FailureSpec::Mode;
  f.mode = m == "off" ? M::kOff : m == "stuck" ? M::kStuck : m == "garbage" ? M::kGarbage
         : m == "truncated" ? M::kTruncated : m == "late" ? M::kLate : m == "intermittent" ? M::kIntermittent
         : M::kNone;
  f.start_s = r.get_double("start_s", 0.0, 0.0, 1e9, "s", "simulated time the failure begins");
  f.duration_s = r.get_double("duration_s", 0.0, 0.0, 1e9, "s", "how long it lasts (0 = forever)");
  f.late_s = r.get_double("late_s", 0.2, 0.0, 60.0, "s", "late: delivery delay after the stamp");
  f.period_s = r.get_double("period_s", 2.0, 0.01, 3600.0, "s", "intermittent: cycle length");
  f.off_fraction = r.get_double("off_fraction", 0.5, 0.0, 1.0, "", "intermittent: share of a cycle without samples");
  f.probability = r.get_double("probability", 1.0, 0.0, 1.0, "", "garbage/truncated: share of samples affected");
  return f;
}

namespace {

/// Pacing, failure injection, counters and health, shared by all sim devices.
template <class Iface, class Sample>
class PacedDevice : public Iface {
 public:
  PacedDevice(std::shared_ptr<const World> world, double rate_hz, double phase_s, FailureSpec failure,
              NoiseStream stream)
      : world_(std::move(world)), rate_hz_(rate_hz), phase_s_(phase_s), failure_(failure), stream_(stream) {}

  void start() override {
    std::lock_guard<std::mutex> l(m_);
    const double now_s = world_->sim_seconds(hal::Clock::now());
    const double k = std::ceil((now_s - phase_s_) * rate_hz_);
    next_k_ = k > 0 ? static_cast<std::uint64_t>(k) : 0;
    running_ = true;
    stop_ = false;
  }
  void stop() override {
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
      running_ = false;
    }
    cv_.notify_all();
  }
  hal::Health health() const override { return health_.get(); }
  hal::DriverCounters counters() const override {
    std::lock_guard<std::mutex> l(m_);
    return counters_;
  }
  std::string driver_name() const override { return "sim"; }

  hal::ReadStatus read(Sample& out, hal::Duration timeout) override {
    const hal::Time deadline = hal::Clock::now() + timeout;
    std::unique_lock<std::mutex> l(m_);
    std::uint64_t k = 0;
    for (;;) {
      if (stop_ || !running_) return hal::ReadStatus::kTimeout;
      const hal::Time now = hal::Clock::now();
      while (deliver_time(next_k_ + 1) <= now) ++next_k_;  // newest sample wins; older ones dropped
      const hal::Time tk = deliver_time(next_k_);
      if (tk > deadline) {
        cv_.wait_until(l, deadline, [&] { return stop_; });
        return hal::ReadStatus::kTimeout;
      }
      if (tk > now) {
        cv_.wait_until(l, tk, [&] { return stop_; });
        continue;
      }
      k = next_k_++;
      const double s = sample_s(k);
      if (failure_.active(s)) {
        if (failure_.mode == FailureSpec::Mode::kOff) continue;
        if (failure_.mode == FailureSpec::Mode::kIntermittent &&
            std::fmod(s - failure_.start_s, failure_.period_s) < failure_.off_fraction * failure_.period_s) {
          continue;
        }
      }
      break;
    }
    l.unlock();
    const double s = sample_s(k);
    const hal::Time t = world_->stamp_at(s);
    const bool active = failure_.active(s);
    Rng rng(hash_key({world_->scenario().seed, static_cast<std::uint64_t>(NoiseStream::kFailure),
                      static_cast<std::uint64_t>(stream_), k}));
    const bool hit = rng.uniform() < failure_.probability;
    if (active && failure_.mode == FailureSpec::Mode::kTruncated && hit) {
      health_.set(hal::HealthState::kDegraded, "truncated frame (injected failure)");
      std::lock_guard<std::mutex> g(m_);
      ++counters_.errors;
      return hal::ReadStatus::kError;
    }
    if (active && failure_.mode == FailureSpec::Mode::kStuck) {
      if (!stuck_) {
        render(t, k, out);
        stuck_ = out;
      } else {
        out = *stuck_;
      }
      out.header.stamp = t;
      out.header.seq = k;
    } else {
      stuck_.reset();
      render(t, k, out);
      if (active && failure_.mode == FailureSpec::Mode::kGarbage && hit) garbage(rng, out);
    }
    if (health_.get().state != hal::HealthState::kOk) health_.set(hal::HealthState::kOk);
    std::lock_guard<std::mutex> g(m_);
    ++counters_.samples;
    return hal::ReadStatus::kOk;
  }

 protected:
  virtual void render(hal::Time t, std::uint64_t k, Sample& out) = 0;
  virtual void garbage(Rng& rng, Sample& out) = 0;
  const World& world() const { return *world_; }

 private:
  double sample_s(std::uint64_t k) const { return phase_s_ + static_cast<double>(k) / rate_hz_; }
  hal::Time deliver_time(std::uint64_t k) const {
    const double s = sample_s(k);
    const double late = failure_.mode == FailureSpec::Mode::kLate && failure_.active(s) ? failure_.late_s : 0.0;
    return world_->stamp_at(s + late);
  }

  std::shared_ptr<const World> world_;
  double rate_hz_, phase_s_;
  FailureSpec failure_;
  NoiseStream stream_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  bool running_ = false, stop_ = false;
  std::uint64_t next_k_ = 0;
  hal::DriverCounters counters_;
  hal::HealthCell health_;
  std::optional<Sample> stuck_;
};

class SimLaser final : public PacedDevice<hal::LaserScanner, hal::LaserScan> {
 public:
  SimLaser(std::shared_ptr<const World> w, int which, double phase, FailureSpec f)
      : PacedDevice(w, which == 0 ? w->sensors().laser_low.rate_hz : w->sensors().laser_high.rate_hz, phase, f,
                    which == 0 ? NoiseStream::kLaserLow : NoiseStream::kLaserHigh),
        which_(which) {}

 protected:
  void render(hal::Time t, std::uint64_t k, hal::LaserScan& out) override { world().render_laser(t, which_, k, out); }
  void garbage(Rng& rng, hal::LaserScan& out) override {
    for (auto& r : out.ranges_m) r = static_cast<float>(rng.uniform(0.0, out.range_max_m));
    for (auto& i : out.intensities) i = static_cast<float>(rng.uniform(0.0, 10000.0));
  }

 private:
  int which_;
};

std::array<double, hal::kJointCount> head_or_zero(const HeadJointsAt& f, hal::Time t) {
  return f ? f(t) : std::array<double, hal::kJointCount>{};
}

class SimTof final : public PacedDevice<hal::TofCamera, hal::TofFrame> {
 public:
  SimTof(std::shared_ptr<const World> w, HeadJointsAt head, double phase, FailureSpec f)
      : PacedDevice(w, w->sensors().tof.rate_hz, phase, f, NoiseStream::kTof), head_(std::move(head)) {}

 protected:
  void render(hal::Time t, std::uint64_t k, hal::TofFrame& out) override {
    world().render_tof(t, head_or_zero(head_, t), k, out);
  }
  void garbage(Rng& rng, hal::TofFrame& out) override {
    for (auto& d : out.depth_m) d = static_cast<float>(rng.uniform(0.0, 6.0));
    for (auto& a : out.amplitude) a = static_cast<float>(rng.uniform(0.0, out.amplitude_max));
  }

 private:
  HeadJointsAt head_;
};

class SimColour final : public PacedDevice<hal::ColourCamera, hal::ColourImage> {
 public:
  SimColour(std::shared_ptr<const World> w, HeadJointsAt head, double phase, FailureSpec f)
      : PacedDevice(w, w->sensors().colour.rate_hz, phase, f, NoiseStream::kColour), head_(std::move(head)) {}

 protected:
  void render(hal::Time t, std::uint64_t k, hal::ColourImage& out) override {
    world().render_colour(t, head_or_zero(head_, t), k, out);
  }
  void garbage(Rng& rng, hal::ColourImage& out) override {
    for (auto& b : out.bgr) b = static_cast<std::uint8_t>(rng.next() & 0xFF);
  }

 private:
  HeadJointsAt head_;
};

class SimOdometry final : public PacedDevice<hal::OdometrySource, hal::Odometry> {
 public:
  SimOdometry(std::shared_ptr<const World> w, double rate, double phase, FailureSpec f)
      : PacedDevice(w, rate, phase, f, NoiseStream::kOdometry) {}

 protected:
  void render(hal::Time t, std::uint64_t k, hal::Odometry& out) override { out = world().odometry(t, k); }
  void garbage(Rng& rng, hal::Odometry& out) override {
    out.x_m += rng.normal(0, 5);
    out.y_m += rng.normal(0, 5);
    out.yaw_rad = rng.uniform(-3.14159, 3.14159);
  }
};

FailureSpec failure_of(config::Reader& params) {
  config::Reader f = params.child("failure", "injected failure (STYLE.md practice 5)");
  FailureSpec spec = read_failure(f);
  f.finish();
  return spec;
}

}  // namespace

std::unique_ptr<hal::LaserScanner> make_sim_laser(std::shared_ptr<const World> world, int which,
                                                  config::Reader& params) {
  if (which != 0 && which != 1) throw std::invalid_argument("make_sim_laser: which must be 0 (low) or 1 (high)");
  const double rate = which == 0 ? world->sensors().laser_low.rate_hz : world->sensors().laser_high.rate_hz;
  const double phase = params.get_double("phase_s", which == 0 ? 0.0 : 0.5 / rate, 0.0, 10.0, "s",
                                         "offset of the sample grid from the scenario start");
  return std::make_unique<SimLaser>(std::move(world), which, phase, failure_of(params));
}

std::unique_ptr<hal::TofCamera> make_sim_tof(std::shared_ptr<const World> world, HeadJointsAt head_at,
                                             config::Reader& params) {
  const double phase = params.get_double("phase_s", 0.005, 0.0, 10.0, "s", "offset of the sample grid from the scenario start");
  return std::make_unique<SimTof>(std::move(world), std::move(head_at), phase, failure_of(params));
}

std::unique_ptr<hal::ColourCamera> make_sim_colour(std::shared_ptr<const World> world, HeadJointsAt head_at,
                                                   config::Reader& params) {
  const double phase = params.get_double("phase_s", 0.02, 0.0, 10.0, "s", "offset of the sample grid from the scenario start");
  return std::make_unique<SimColour>(std::move(world), std::move(head_at), phase, failure_of(params));
}

std::unique_ptr<hal::OdometrySource> make_sim_odometry(std::shared_ptr<const World> world, config::Reader& params) {
  const double rate = params.get_double("rate_hz", 50.0, 1.0, 1000.0, "Hz", "odometry rate");
  const double phase = params.get_double("phase_s", 0.0, 0.0, 10.0, "s", "offset of the sample grid from the scenario start");
  return std::make_unique<SimOdometry>(std::move(world), rate, phase, failure_of(params));
}

void read(config::Reader& r, LaserProfile& p) {
  p.fov_deg = r.get_double("fov_deg", p.fov_deg, 1, 360, "deg", "field of view");
  p.resolution_deg = r.get_double("resolution_deg", p.resolution_deg, 0.01, 10, "deg", "angle between beams");
  p.rate_hz = r.get_double("rate_hz", p.rate_hz, 0.1, 1000, "Hz", "scan rate");
  p.range_max_m = r.get_double("range_max_m", p.range_max_m, 0.1, 1000, "m", "maximum range (no return beyond)");
  p.range_min_m = r.get_double("range_min_m", p.range_min_m, 0.0, 10, "m", "minimum range");
  p.noise_sd_m = r.get_double("noise_sd_m", p.noise_sd_m, 0.0, 1, "m", "range noise standard deviation");
}

void read(config::Reader& r, TofProfile& p) {
  const std::string model = r.get_string("model", "sr4000", "defaults: MESA SR4000 or a modern 512x424 ToF", {"sr4000", "modern"});
  p = model == "modern" ? tof_profile_modern() : tof_profile_sr4000();
  p.width = r.get_int("width", p.width, 8, 4096, "px", "image width");
  p.height = r.get_int("height", p.height, 8, 4096, "px", "image height");
  p.hfov_deg = r.get_double("hfov_deg", p.hfov_deg, 1, 170, "deg", "horizontal field of view");
  p.vfov_deg = r.get_double("vfov_deg", p.vfov_deg, 1, 170, "deg", "vertical field of view");
  p.rate_hz = r.get_double("rate_hz", p.rate_hz, 0.1, 1000, "Hz", "frame rate");
  p.unambiguous_range_m = r.get_double("unambiguous_range_m", p.unambiguous_range_m, 0.5, 100, "m", "unambiguous range");
  p.noise_sd_at_1m_m = r.get_double("noise_sd_at_1m_m", p.noise_sd_at_1m_m, 0, 1, "m", "depth noise sd at 1 m, full amplitude");
  p.amplitude_min = r.get_double("amplitude_min", p.amplitude_min, 0, 1, "", "amplitude below which pixels are invalid");
}

void read(config::Reader& r, ColourProfile& p) {
  p.width = r.get_int("width", p.width, 8, 8192, "px", "image width");
  p.height = r.get_int("height", p.height, 8, 8192, "px", "image height");
  p.hfov_deg = r.get_double("hfov_deg", p.hfov_deg, 1, 170, "deg", "horizontal field of view");
  p.rate_hz = r.get_double("rate_hz", p.rate_hz, 0.1, 1000, "Hz", "frame rate");
  p.noise_sd = r.get_double("noise_sd", p.noise_sd, 0, 50, "grey levels", "pixel noise sd");
}

SensorProfiles read_sensor_profiles(config::Reader& r) {
  SensorProfiles s;
  auto sub = [&](const char* key, const char* what, auto& prof) {
    config::Reader c = r.child(key, what);
    read(c, prof);
    c.finish();
  };
  sub("laser_low", "low laser (legs), Hokuyo UTM-30LX defaults", s.laser_low);
  sub("laser_high", "high laser (torsos), Hokuyo UTM-30LX defaults", s.laser_high);
  sub("tof", "ToF camera", s.tof);
  sub("colour", "colour camera", s.colour);
  return s;
}

}  // namespace att::sim
