#include "drivers/replay/mcap_driver.hpp"

#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "drivers/replay/mcap_source.hpp"

namespace att::drivers::replay {
namespace {

constexpr const char* kRoles[kMcapRoles] = {"laser_low", "laser_high", "tof", "colour", "odometry", "joints"};
constexpr std::size_t kDepth = 8;

std::size_t role_index(const std::string& role) {
  for (std::size_t i = 0; i < kMcapRoles; ++i)
    if (role == kRoles[i]) return i;
  throw std::runtime_error("mcap: no device role '" + role + "'");
}

// Bounded ring of preallocated samples: the reader thread fills, the driver thread takes.
template <class T>
struct Ring {
  std::vector<T> slots = std::vector<T>(kDepth);
  std::size_t head = 0, count = 0;
  void push(const T& v, std::atomic<std::uint64_t>& dropped) {
    if (count == kDepth) {  // drop the oldest
      head = (head + 1) % kDepth;
      --count;
      dropped.fetch_add(1, std::memory_order_relaxed);
    }
    slots[(head + count) % kDepth] = v;
    ++count;
  }
  void pop(T& out) {
    out = slots[head];
    head = (head + 1) % kDepth;
    --count;
  }
};

class McapPlayer : public SampleVisitor {
 public:
  static std::shared_ptr<McapPlayer> get(const std::string& file, double rate) {
    static std::mutex mu;
    static std::map<std::string, std::weak_ptr<McapPlayer>> players;
    std::lock_guard<std::mutex> l(mu);
    const std::string key = file + "@" + std::to_string(rate);
    if (auto p = players[key].lock()) return p;
    auto p = std::make_shared<McapPlayer>(file, rate);
    players[key] = p;
    return p;
  }
  McapPlayer(std::string file, double rate) : file_(std::move(file)), rate_(rate) { opt_.topics.fill(""); }
  ~McapPlayer() override { halt(); }

  void want(std::size_t role, const std::string& topic) {
    std::lock_guard<std::mutex> l(mu_);
    opt_.topics[role] = topic;
  }
  void start() {
    std::lock_guard<std::mutex> l(mu_);
    if (started_) return;
    started_ = true;
    anchor_ = hal::Clock::now();
    thread_ = std::thread([this] { loop(); });
  }
  void halt() {
    {
      std::lock_guard<std::mutex> l(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  template <class T>
  hal::ReadStatus read(std::size_t role, T& out, hal::Duration timeout) {
    std::unique_lock<std::mutex> l(mu_);
    Ring<T>& r = ring<T>(role);
    if (!cv_.wait_for(l, timeout, [&] { return r.count > 0 || ended_ || stop_; })) return hal::ReadStatus::kTimeout;
    if (r.count > 0) {
      r.pop(out);
      ++samples_[role];
      return hal::ReadStatus::kOk;
    }
    if (!error_.empty()) return hal::ReadStatus::kError;
    return hal::ReadStatus::kEnd;
  }
  hal::Health health() const {
    std::lock_guard<std::mutex> l(mu_);
    if (!error_.empty()) return {hal::HealthState::kFailed, error_};
    if (!warning_.empty()) return {hal::HealthState::kDegraded, warning_};
    return {};
  }
  hal::DriverCounters counters(std::size_t role) const {
    std::lock_guard<std::mutex> l(mu_);
    return {samples_[role], dropped_[role].load() + undecodable_, 0};
  }

 private:
  void loop() {
    try {
      McapSource src(file_, opt_);
      const auto scan = src.run(*this, [this] {
        std::lock_guard<std::mutex> l(mu_);
        return !stop_;
      });
      std::lock_guard<std::mutex> l(mu_);
      undecodable_ = src.errors();
      if (src.errors()) warning_ = std::to_string(src.errors()) + " messages did not decode, e.g. " + src.last_error();
      if (!scan.complete && scan.reason != "stopped") warning_ = "file cut short: " + scan.reason;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> l(mu_);
      error_ = file_ + ": " + e.what();
    }
    {
      std::lock_guard<std::mutex> l(mu_);
      ended_ = true;
    }
    cv_.notify_all();
  }

  // Waits until the sample's release time, restamps it and queues it.
  template <class T>
  void deliver(std::size_t role, const T& s) {
    std::unique_lock<std::mutex> l(mu_);
    if (!have_origin_) {
      origin_ = s.header.stamp;
      have_origin_ = true;
    }
    const hal::Time at = anchor_ + std::chrono::duration_cast<hal::Duration>((s.header.stamp - origin_) / rate_);
    cv_.wait_until(l, at, [this] { return stop_; });
    if (stop_) return;
    Ring<T>& r = ring<T>(role);
    r.push(s, dropped_[role]);
    r.slots[(r.head + r.count - 1) % kDepth].header.stamp = at;
    l.unlock();
    cv_.notify_all();
  }
  void on_laser(int which, const hal::LaserScan& s) override { deliver(static_cast<std::size_t>(which), s); }
  void on_tof(const hal::TofFrame& f) override { deliver(2, f); }
  void on_colour(const hal::ColourImage& c) override { deliver(3, c); }
  void on_odometry(const hal::Odometry& o) override { deliver(4, o); }
  void on_joints(const hal::JointStates& j) override { deliver(5, j); }

  template <class T>
  Ring<T>& ring(std::size_t role) {
    if constexpr (std::is_same_v<T, hal::LaserScan>) return role == 0 ? low_ : high_;
    else if constexpr (std::is_same_v<T, hal::TofFrame>) return tof_;
    else if constexpr (std::is_same_v<T, hal::ColourImage>) return colour_;
    else if constexpr (std::is_same_v<T, hal::Odometry>) return odom_;
    else return joints_;
  }

  std::string file_;
  double rate_;
  McapOptions opt_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::thread thread_;
  bool started_ = false, stop_ = false, ended_ = false, have_origin_ = false;
  hal::Time anchor_{}, origin_{};
  std::string error_, warning_;
  std::uint64_t undecodable_ = 0;
  std::array<std::uint64_t, kMcapRoles> samples_{};
  std::array<std::atomic<std::uint64_t>, kMcapRoles> dropped_{};
  Ring<hal::LaserScan> low_, high_;
  Ring<hal::TofFrame> tof_;
  Ring<hal::ColourImage> colour_;
  Ring<hal::Odometry> odom_;
  Ring<hal::JointStates> joints_;
};

struct Params {
  std::string file, topic;
  double rate = 1;
};

Params read_params(config::Reader& r, std::size_t role) {
  Params p;
  p.file = r.get_string("file", "", "MCAP file to replay (ours or a rosbag2 .mcap)");
  if (p.file.empty()) r.fail("file", "the mcap driver needs a file");
  p.topic = r.get_string("topic", McapOptions{}.topics[role], "topic to replay into this device");
  p.rate = r.get_double("rate", 1.0, 0.01, 100.0, "", "replay speed (1 = real time)");
  r.finish();
  // a clear error now: the file opens, the topic is there and of the right type
  McapOptions o;
  o.topics.fill("");
  o.topics[role] = p.topic;
  McapSource check(p.file, o);
  if (!check.has(role)) throw std::runtime_error("mcap: " + p.file + " has no topic " + p.topic + " for " + kRoles[role]);
  return p;
}

template <class Base, class T>
class McapDevice : public Base {
 public:
  McapDevice(const Params& p, std::size_t role) : role_(role), player_(McapPlayer::get(p.file, p.rate)) {
    player_->want(role, p.topic);
  }
  void start() override { player_->start(); }
  void stop() override { player_->halt(); }
  hal::Health health() const override { return player_->health(); }
  hal::DriverCounters counters() const override { return player_->counters(role_); }
  std::string driver_name() const override { return "mcap"; }
  hal::ReadStatus read(T& out, hal::Duration timeout) override { return player_->read(role_, out, timeout); }

 protected:
  std::size_t role_;
  std::shared_ptr<McapPlayer> player_;
};

class McapJoints final : public McapDevice<hal::JointBus, hal::JointStates> {
 public:
  using McapDevice::McapDevice;
  void command(const hal::JointCommand&) override {}  // a recording does not move
};

template <class Base, class T>
std::unique_ptr<Base> make(config::Reader& r, const std::string& role) {
  const std::size_t i = role_index(role);
  return std::make_unique<McapDevice<Base, T>>(read_params(r, i), i);
}

}  // namespace

std::unique_ptr<hal::LaserScanner> make_mcap_laser(config::Reader& r, const std::string& role) {
  return make<hal::LaserScanner, hal::LaserScan>(r, role);
}
std::unique_ptr<hal::TofCamera> make_mcap_tof(config::Reader& r, const std::string& role) {
  return make<hal::TofCamera, hal::TofFrame>(r, role);
}
std::unique_ptr<hal::ColourCamera> make_mcap_colour(config::Reader& r, const std::string& role) {
  return make<hal::ColourCamera, hal::ColourImage>(r, role);
}
std::unique_ptr<hal::OdometrySource> make_mcap_odometry(config::Reader& r, const std::string& role) {
  return make<hal::OdometrySource, hal::Odometry>(r, role);
}
std::unique_ptr<hal::JointBus> make_mcap_joints(config::Reader& r, const std::string& role) {
  const std::size_t i = role_index(role);
  return std::make_unique<McapJoints>(read_params(r, i), i);
}

}  // namespace att::drivers::replay
