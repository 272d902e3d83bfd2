#include "drivers/replay/replay_driver.hpp"

#include <map>
#include <thread>

namespace att::drivers::replay {

namespace {

// Header stamp of a Header-first message (seq u32, then sec u32, nsec u32); zero if the
// message is too short (the deserialiser reports that properly).
RosTime peek_header_stamp(const std::vector<std::uint8_t>& b) {
  RosTime t;
  if (b.size() < 12) return t;
  auto u32 = [&](std::size_t i) {
    return static_cast<std::uint32_t>(b[i]) | (static_cast<std::uint32_t>(b[i + 1]) << 8) |
           (static_cast<std::uint32_t>(b[i + 2]) << 16) | (static_cast<std::uint32_t>(b[i + 3]) << 24);
  };
  t.sec = u32(4);
  t.nsec = u32(8);
  return t;
}

bool replayable(const std::string& type) { return is_laser_scan_type(type) || is_odometry_type(type); }

// Process-wide anchors: bag path -> steady-clock instant of the bag's origin.
std::mutex g_anchor_mutex;
std::map<std::string, hal::Time> g_anchors;

hal::Time anchor_for(const std::string& path) {
  std::lock_guard<std::mutex> l(g_anchor_mutex);
  auto it = g_anchors.find(path);
  if (it == g_anchors.end()) it = g_anchors.emplace(path, hal::Clock::now()).first;
  return it->second;
}

}  // namespace

RosTime bag_stamp_origin(BagReader& bag) {
  std::vector<std::uint8_t> buf;
  bool have = false;
  RosTime best;
  std::vector<bool> seen(bag.connections().size(), false);
  for (const auto& m : bag.messages()) {
    if (seen[m.connection] || !replayable(bag.connection(m).type)) continue;
    seen[m.connection] = true;
    bag.read(m, buf);
    RosTime t = peek_header_stamp(buf);
    if (t.is_zero()) t = m.time;
    if (!have || t.ns() < best.ns()) best = t;
    have = true;
  }
  return best;
}

ReplayOptions read_replay_options(config::Reader& r) {
  ReplayOptions o;
  o.bag_path = r.get_string("bag", "", "ROS 1 bag (format 2.0) to replay");
  if (o.bag_path.empty()) r.fail("bag", "the replay driver needs a bag file");
  o.topic = r.get_string("topic", "", "topic to replay (empty: the only topic of the device's message type)");
  o.rate = r.get_double("rate", 1.0, 0.0, 1000.0, "", "replay speed (1 = real time, 0 = as fast as possible)");
  const std::string t = r.get_string("time", "now", "sample stamps: now (shifted to the start) or recorded",
                                     {"now", "recorded"});
  o.time = t == "recorded" ? TimeMap::kRecorded : TimeMap::kNow;
  return o;
}

class BagTopicReplay {
 public:
  BagTopicReplay(ReplayOptions o, bool (*type_ok)(const std::string&), const char* type_name)
      : opt_(std::move(o)), type_ok_(type_ok), type_name_(type_name) {}

  void configure() {
    try {
      bag_ = std::make_unique<BagReader>(opt_.bag_path);
    } catch (const BagError& e) {
      health_.set(hal::HealthState::kFailed, e.what());
      throw std::runtime_error(std::string("replay: ") + e.what());
    }
    if (opt_.topic.empty()) {
      for (const auto& c : bag_->connections()) {
        if (!type_ok_(c.type) || c.topic == opt_.topic) continue;
        if (!opt_.topic.empty())
          fail_config("bag has several " + std::string(type_name_) + " topics (" + opt_.topic + ", " + c.topic +
                      "): set `topic`");
        opt_.topic = c.topic;
      }
      if (opt_.topic.empty()) fail_config("bag has no " + std::string(type_name_) + " topic");
    } else {
      const std::string type = bag_->topic_type(opt_.topic);
      if (type.empty()) fail_config("bag has no topic '" + opt_.topic + "'");
      if (!type_ok_(type)) fail_config("topic '" + opt_.topic + "' is " + type + ", not " + type_name_);
    }
    msgs_ = bag_->messages(std::vector<std::string>{opt_.topic});
    origin_ = bag_stamp_origin(*bag_);
    next_ = 0;
    health_.set(hal::HealthState::kOk);
  }

  void start() {
    if (!bag_) configure();
    std::lock_guard<std::mutex> l(m_);
    stopping_ = false;
    anchor_ = anchor_for(opt_.bag_path);
  }

  void stop() {
    {
      std::lock_guard<std::mutex> l(m_);
      stopping_ = true;
    }
    cv_.notify_all();
  }

  // Fetches the next message's bytes and stamp, waiting for its due time.
  hal::ReadStatus next(std::vector<std::uint8_t>& bytes, hal::Time& stamp, hal::Duration timeout) {
    if (!bag_) return hal::ReadStatus::kError;
    if (!pending_) {
      if (next_ >= msgs_.size()) return hal::ReadStatus::kEnd;
      try {
        bag_->read(msgs_[next_], pending_bytes_);
      } catch (const BagError& e) {
        ++errors_;
        health_.set(hal::HealthState::kFailed, e.what());
        return hal::ReadStatus::kError;
      }
      pending_stamp_ = peek_header_stamp(pending_bytes_);
      if (pending_stamp_.is_zero()) pending_stamp_ = msgs_[next_].time;
      pending_ = true;
    }
    const bool paced = opt_.rate > 0.0;
    hal::Time shifted = anchor_;
    if (paced) {
      const double dt = (static_cast<double>(pending_stamp_.ns()) - static_cast<double>(origin_.ns())) * 1e-9;
      shifted = anchor_ + hal::from_seconds(dt / opt_.rate);
      std::unique_lock<std::mutex> l(m_);
      const hal::Time deadline = hal::Clock::now() + timeout;
      const hal::Time wake = shifted < deadline ? shifted : deadline;
      cv_.wait_until(l, wake, [&] { return stopping_; });
      if (stopping_ || hal::Clock::now() < shifted) return hal::ReadStatus::kTimeout;
    }
    stamp = (paced && opt_.time == TimeMap::kNow) ? shifted : to_hal_time(pending_stamp_);
    bytes.swap(pending_bytes_);
    pending_ = false;
    ++next_;
    return hal::ReadStatus::kOk;
  }

  void count_sample() { ++samples_; }
  void count_error(const std::string& why) {
    ++errors_;
    health_.set(hal::HealthState::kDegraded, why);
  }
  hal::Health health() const { return health_.get(); }
  hal::DriverCounters counters() const {
    hal::DriverCounters c;
    c.samples = samples_.load();
    c.errors = errors_.load();
    return c;
  }
  const std::string& where() const { return opt_.bag_path; }
  const std::string& topic() const { return opt_.topic; }

 private:
  [[noreturn]] void fail_config(const std::string& what) {
    const std::string msg = "replay: " + opt_.bag_path + ": " + what;
    health_.set(hal::HealthState::kFailed, msg);
    throw std::runtime_error(msg);
  }

  ReplayOptions opt_;
  bool (*type_ok_)(const std::string&);
  const char* type_name_;
  std::unique_ptr<BagReader> bag_;
  std::vector<BagMessageRef> msgs_;
  std::size_t next_ = 0;
  RosTime origin_;
  hal::Time anchor_{};
  bool pending_ = false;
  std::vector<std::uint8_t> pending_bytes_;
  RosTime pending_stamp_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stopping_ = false;
  hal::HealthCell health_;
  std::atomic<std::uint64_t> samples_{0}, errors_{0};
};

namespace {

// The next message of the topic as a hal sample; a message that does not deserialize is
// counted, logged through the health reason and skipped (the replay goes on).
template <class RosMsg, class Sample>
hal::ReadStatus read_next(BagTopicReplay& impl, Sample& out, hal::Duration timeout) {
  thread_local std::vector<std::uint8_t> bytes;
  thread_local RosMsg msg;
  for (;;) {
    hal::Time stamp;
    const hal::ReadStatus s = impl.next(bytes, stamp, timeout);
    if (s != hal::ReadStatus::kOk) return s;
    try {
      deserialize(bytes.data(), bytes.size(), msg);
    } catch (const MessageError& e) {
      impl.count_error(impl.where() + " " + impl.topic() + ": " + e.what());
      continue;
    }
    to_hal(msg, out);
    out.header.stamp = stamp;
    impl.count_sample();
    return s;
  }
}

}  // namespace

// ---------------------------------------------------------------- laser ----

ReplayLaserScanner::ReplayLaserScanner(ReplayOptions o)
    : impl_(std::make_unique<BagTopicReplay>(std::move(o), &is_laser_scan_type, "sensor_msgs/LaserScan")) {}
ReplayLaserScanner::~ReplayLaserScanner() = default;
void ReplayLaserScanner::configure() { impl_->configure(); }
void ReplayLaserScanner::start() { impl_->start(); }
void ReplayLaserScanner::stop() { impl_->stop(); }
hal::Health ReplayLaserScanner::health() const { return impl_->health(); }
hal::DriverCounters ReplayLaserScanner::counters() const { return impl_->counters(); }

hal::ReadStatus ReplayLaserScanner::read(hal::LaserScan& out, hal::Duration timeout) {
  return read_next<RosLaserScan>(*impl_, out, timeout);
}

// ---------------------------------------------------------------- odometry ----

ReplayOdometry::ReplayOdometry(ReplayOptions o)
    : impl_(std::make_unique<BagTopicReplay>(std::move(o), &is_odometry_type, "nav_msgs/Odometry")) {}
ReplayOdometry::~ReplayOdometry() = default;
void ReplayOdometry::configure() { impl_->configure(); }
void ReplayOdometry::start() { impl_->start(); }
void ReplayOdometry::stop() { impl_->stop(); }
hal::Health ReplayOdometry::health() const { return impl_->health(); }
hal::DriverCounters ReplayOdometry::counters() const { return impl_->counters(); }

hal::ReadStatus ReplayOdometry::read(hal::Odometry& out, hal::Duration timeout) {
  return read_next<RosOdometry>(*impl_, out, timeout);
}

std::unique_ptr<hal::LaserScanner> make_replay_laser_scanner(config::Reader& r) {
  auto d = std::make_unique<ReplayLaserScanner>(read_replay_options(r));
  d->configure();
  return d;
}

std::unique_ptr<hal::OdometrySource> make_replay_odometry(config::Reader& r) {
  auto d = std::make_unique<ReplayOdometry>(read_replay_options(r));
  d->configure();
  return d;
}

}  // namespace att::drivers::replay
