#include "drivers/ros2in/ros2in.hpp"

#include <pthread.h>
#include <sched.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>

#include "drivers/dds/dds.hpp"
#include "drivers/ros2msg/convert.hpp"
#include "hal/geometry.hpp"
#include "ros2_types.h"

namespace att::ros2in {

namespace {

using namespace std::chrono_literals;

class Malformed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Common {
  std::string role;
  bool header_stamps = true;
  double max_stamp_offset_s = 1.0;
};

std::string read_topic(config::Reader& r, const std::string& key, const std::string& def, const std::string& what) {
  std::string t = r.get_string(key, def, what);
  if (t.size() < 2 || t[0] != '/' || t.back() == '/' || t.find("//") != std::string::npos)
    r.fail(key, "'" + t + "' is not an absolute ROS topic name (/name)");
  return t;
}

Common read_common(config::Reader& r, const std::string& role) {
  Common c;
  c.role = role;
  const std::string s = r.get_string("stamp", "header",
                                     "sample time: header (the message's wall-clock stamp) or receive (its arrival; "
                                     "for publishers on sim time)",
                                     {"header", "receive"});
  c.header_stamps = s == "header";
  c.max_stamp_offset_s = r.get_double("max_stamp_offset_s", 1.0, 0.001, 3600.0, "s",
                                      "a header stamp further than this from the wall clock makes the sample malformed");
  return c;
}

std::chrono::nanoseconds wall_minus_steady() {
  using std::chrono::duration_cast;
  using std::chrono::nanoseconds;
  return duration_cast<nanoseconds>(std::chrono::system_clock::now().time_since_epoch()) -
         duration_cast<nanoseconds>(hal::Clock::now().time_since_epoch());
}

/// One device on DDS topics: readers on the shared participant, a reader thread that
/// takes CDR bytes and converts them (convert(), per device class), a ring of converted
/// samples that read() swaps out.
template <class Base, class Sample>
class TopicDevice : public Base {
 public:
  static constexpr std::size_t kRing = 4;

  TopicDevice(Common c, const DdsOptionsFn& dds) : c_(std::move(c)) {
    if (!dds) throw std::runtime_error(c_.role + ": ros2 driver without DDS options");
    dds::ParticipantOptions o;
    std::tie(o.domain, o.config_file) = dds();
    try {
      pp_ = dds::shared_participant(o);
    } catch (const dds::Error& e) {
      throw std::runtime_error(c_.role + ": " + e.what());
    }
  }
  ~TopicDevice() override {
    stop_thread();
    for (auto r : readers_) dds_delete(r);
  }
  TopicDevice(const TopicDevice&) = delete;
  TopicDevice& operator=(const TopicDevice&) = delete;

  void start() override {
    if (thread_.joinable()) return;
    ws_ = dds_create_waitset(pp_->handle());
    guard_ = dds_create_guardcondition(pp_->handle());
    if (ws_ < 0 || guard_ < 0) throw std::runtime_error(c_.role + ": cannot create a DDS waitset");
    dds_waitset_attach(ws_, guard_, -1);
    for (std::size_t i = 0; i < readers_.size(); ++i) {
      const dds_entity_t rc = dds_create_readcondition(readers_[i], DDS_ANY_STATE);
      if (rc < 0) throw std::runtime_error(c_.role + ": cannot create a DDS read condition");
      conds_.push_back(rc);
      dds_waitset_attach(ws_, rc, static_cast<dds_attach_t>(i));
    }
    running_ = true;
    thread_ = std::thread([this] { loop(); });
  }
  void stop() override { stop_thread(); }

  hal::Health health() const override {
    const hal::Time now = hal::Clock::now();
    std::lock_guard<std::mutex> l(mu_);
    if (last_bad_ > last_good_ && now - last_bad_ < 1s)
      return {hal::HealthState::kDegraded, "dropping malformed samples on " + topics() + ": " + last_error_};
    if (last_good_ == hal::Time{} || now - last_good_ > 1s) {
      int matched = 0;
      for (auto r : readers_) matched += std::max(0, dds::matched_writers(r));
      return {hal::HealthState::kDegraded, std::string(last_good_ == hal::Time{} ? "no sample yet" : "no sample for 1 s") +
                                               " on " + topics() + " (" + std::to_string(matched) + " writers matched)"};
    }
    return {};
  }
  hal::DriverCounters counters() const override {
    std::lock_guard<std::mutex> l(mu_);
    return {samples_, errors_, 0};
  }
  std::string driver_name() const override { return "ros2"; }

  hal::ReadStatus read(Sample& out, hal::Duration timeout) override {
    std::unique_lock<std::mutex> l(mu_);
    cv_.wait_for(l, timeout, [this] { return count_ > 0; });
    if (count_ == 0) return hal::ReadStatus::kTimeout;
    std::swap(out, ring_[head_]);
    head_ = (head_ + 1) % kRing;
    --count_;
    return hal::ReadStatus::kOk;
  }

 protected:
  /// A reader on ROS topic `ros_topic` (sensor-data QoS); its index is convert()'s `which`.
  void add_reader(const std::string& ros_topic, const dds_topic_descriptor_t* desc, const char* ros_type) {
    try {
      readers_.push_back(pp_->reader("rt" + ros_topic, desc, ros_type, dds::Qos::kSensor));
    } catch (const dds::Error& e) {
      throw std::runtime_error(c_.role + ": " + e.what());
    }
    names_.push_back(ros_topic);
    cyclone_seen_.push_back(dds::deserialization_failures("rt" + ros_topic));  // before this device: not ours
  }
  /// Decodes one sample of reader `which` into `out`; true when `out` is a new sample
  /// (a ToF depth image waits for its intensity image). Throws on malformed input.
  virtual bool convert(std::size_t which, const std::uint8_t* data, std::size_t size, Sample& out) = 0;

  Common c_;

 private:
  std::string topics() const {
    std::string s;
    for (const auto& n : names_) s += (s.empty() ? "" : " + ") + n;
    return s;
  }
  void stop_thread() {
    if (!thread_.joinable()) return;
    running_ = false;
    dds_set_guardcondition(guard_, true);
    thread_.join();
    for (auto c : conds_) dds_delete(c);
    conds_.clear();
    dds_delete(guard_);
    dds_delete(ws_);
  }
  void loop() {
    // never a real-time thread, whatever the thread that started it was
    sched_param sp{};
    sp.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
    pthread_setname_np(pthread_self(), ("ros2_" + c_.role).substr(0, 15).c_str());
    std::vector<std::uint8_t> bytes;
    while (running_.load()) {
      dds_attach_t trig[4];
      dds_waitset_wait(ws_, trig, 4, DDS_MSECS(100));
      for (std::size_t i = 0; i < readers_.size(); ++i) drain(i, bytes);
      count_cyclone_drops();
    }
  }
  // samples Cyclone could not deserialise never reach the reader: counted from its log
  // (dds::deserialization_failures), as errors like the ones convert() throws on
  void count_cyclone_drops() {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      std::string why;
      const std::uint64_t n = dds::deserialization_failures("rt" + names_[i], &why);
      if (n == cyclone_seen_[i]) continue;
      std::lock_guard<std::mutex> l(mu_);
      errors_ += n - cyclone_seen_[i];
      cyclone_seen_[i] = n;
      last_bad_ = hal::Clock::now();
      last_error_ = "not deserialisable (Cyclone DDS: " + why + ")";
    }
  }
  void drain(std::size_t i, std::vector<std::uint8_t>& bytes) {
    constexpr std::uint32_t kMax = 8;
    ddsi_serdata* sd[kMax];
    dds_sample_info_t info[kMax];
    for (;;) {
      const dds_return_t n = dds_takecdr(readers_[i], sd, kMax, info, DDS_ANY_STATE);
      if (n <= 0) return;
      for (dds_return_t k = 0; k < n; ++k) {
        if (info[k].valid_data) {
          const std::uint32_t size = ddsi_serdata_size(sd[k]);  // encapsulation header + CDR
          bytes.resize(size);
          ddsi_serdata_to_ser(sd[k], 0, size, bytes.data());
          on_bytes(i, bytes);
        }
        ddsi_serdata_unref(sd[k]);
      }
      if (static_cast<std::uint32_t>(n) < kMax) return;
    }
  }
  void on_bytes(std::size_t which, const std::vector<std::uint8_t>& b) {
    const hal::Time rx = hal::Clock::now();
    try {
      if (!convert(which, b.data(), b.size(), work_)) return;
      restamp(work_.header, rx);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> l(mu_);
      ++errors_;
      last_bad_ = rx;
      last_error_ = e.what();
      return;
    }
    {
      std::lock_guard<std::mutex> l(mu_);
      work_.header.seq = seq_++;
      if (count_ == kRing) {  // the reading thread is behind: the oldest goes
        head_ = (head_ + 1) % kRing;
        --count_;
      }
      std::swap(ring_[(head_ + count_) % kRing], work_);
      ++count_;
      ++samples_;
      last_good_ = rx;
    }
    cv_.notify_one();
  }
  void restamp(hal::SampleHeader& h, hal::Time rx) const {
    if (!c_.header_stamps) {
      h.stamp = rx;
      return;
    }
    // to_hal() made the ROS stamp a hal time of the same nanosecond count: wall -> steady
    const hal::Time t(h.stamp.time_since_epoch() - wall_minus_steady());
    const double off = hal::to_seconds(t - rx);
    if (!(std::abs(off) <= c_.max_stamp_offset_s))
      throw Malformed("header stamp " + std::to_string(off) + " s from the wall clock (max_stamp_offset_s " +
                      std::to_string(c_.max_stamp_offset_s) + "; stamp: receive for sim time)");
    h.stamp = t;
  }

  std::shared_ptr<dds::Participant> pp_;
  std::vector<dds_entity_t> readers_, conds_;
  std::vector<std::string> names_;
  std::vector<std::uint64_t> cyclone_seen_;  // reader thread (after construction)
  dds_entity_t ws_ = 0, guard_ = 0;
  std::thread thread_;
  std::atomic<bool> running_{false};
  Sample work_{};  // reader thread only
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::array<Sample, kRing> ring_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t samples_ = 0, errors_ = 0, seq_ = 0;
  hal::Time last_good_{}, last_bad_{};
  std::string last_error_;
};

// ---------------------------------------------------------------- devices ----

class Laser final : public TopicDevice<hal::LaserScanner, hal::LaserScan> {
 public:
  Laser(Common c, const std::string& topic, const DdsOptionsFn& dds) : TopicDevice(std::move(c), dds) {
    add_reader(topic, &sensor_msgs_msg_dds__LaserScan__desc, "sensor_msgs/msg/LaserScan");
  }

  ~Laser() override { stop(); }  // before the members convert() uses go

 protected:
  bool convert(std::size_t, const std::uint8_t* p, std::size_t n, hal::LaserScan& out) override {
    ros2msg::decode(p, n, msg_);
    if (msg_.ranges.empty()) throw Malformed("sensor_msgs/msg/LaserScan: no ranges");
    if (msg_.angle_increment == 0.f) throw Malformed("sensor_msgs/msg/LaserScan: angle_increment is 0");
    ros2msg::to_hal(msg_, out);
    return true;
  }

 private:
  ros2msg::LaserScan msg_;
};

class Odometry final : public TopicDevice<hal::OdometrySource, hal::Odometry> {
 public:
  Odometry(Common c, const std::string& topic, const DdsOptionsFn& dds) : TopicDevice(std::move(c), dds) {
    add_reader(topic, &nav_msgs_msg_dds__Odometry__desc, "nav_msgs/msg/Odometry");
  }

  ~Odometry() override { stop(); }  // before the members convert() uses go

 protected:
  bool convert(std::size_t, const std::uint8_t* p, std::size_t n, hal::Odometry& out) override {
    ros2msg::decode(p, n, msg_);
    ros2msg::to_hal(msg_, out);
    for (double v : {out.x_m, out.y_m, out.yaw_rad, out.vx_m_s, out.vy_m_s, out.wz_rad_s})
      if (!std::isfinite(v)) throw Malformed("nav_msgs/msg/Odometry: a pose or twist value is not finite");
    return true;
  }

 private:
  ros2msg::Odometry msg_;
};

/// Intrinsics of a w x h image from a horizontal field of view, kept for the last size.
struct FovIntrinsics {
  double hfov_deg = 0;
  hal::Intrinsics k;
  const hal::Intrinsics& of(int w, int h) {
    if (k.width != w || k.height != h) k = hal::intrinsics_from_fov(w, h, hfov_deg);
    return k;
  }
};

class Colour final : public TopicDevice<hal::ColourCamera, hal::ColourImage> {
 public:
  Colour(Common c, bool compressed, const std::string& topic, double hfov_deg, const DdsOptionsFn& dds)
      : TopicDevice(std::move(c), dds), compressed_(compressed) {
    fov_.hfov_deg = hfov_deg;
    if (compressed)
      add_reader(topic, &sensor_msgs_msg_dds__CompressedImage__desc, "sensor_msgs/msg/CompressedImage");
    else
      add_reader(topic, &sensor_msgs_msg_dds__Image__desc, "sensor_msgs/msg/Image");
  }

  ~Colour() override { stop(); }  // before the members convert() uses go

 protected:
  bool convert(std::size_t, const std::uint8_t* p, std::size_t n, hal::ColourImage& out) override {
    if (compressed_) {
      ros2msg::decode(p, n, jpeg_);
      ros2msg::to_hal(jpeg_, out);
    } else {
      ros2msg::decode(p, n, img_);
      if (img_.width == 0 || img_.height == 0) throw Malformed("sensor_msgs/msg/Image: empty image");
      ros2msg::to_hal(img_, out);
    }
    out.intrinsics = fov_.of(out.intrinsics.width, out.intrinsics.height);
    return true;
  }

 private:
  bool compressed_;
  FovIntrinsics fov_;
  ros2msg::Image img_;
  ros2msg::CompressedImage jpeg_;
};

class Tof final : public TopicDevice<hal::TofCamera, hal::TofFrame> {
 public:
  Tof(Common c, bool depth, const std::string& topic, const std::string& intensity_topic, double hfov_deg,
      float amplitude_max, const DdsOptionsFn& dds)
      : TopicDevice(std::move(c), dds), depth_(depth), amplitude_max_(amplitude_max) {
    fov_.hfov_deg = hfov_deg;
    if (!depth) {
      add_reader(topic, &sensor_msgs_msg_dds__PointCloud2__desc, "sensor_msgs/msg/PointCloud2");
      return;
    }
    add_reader(topic, &sensor_msgs_msg_dds__Image__desc, "sensor_msgs/msg/Image");
    with_intensity_ = !intensity_topic.empty();
    if (with_intensity_) add_reader(intensity_topic, &sensor_msgs_msg_dds__Image__desc, "sensor_msgs/msg/Image");
  }

  ~Tof() override { stop(); }  // before the members convert() uses go

 protected:
  bool convert(std::size_t which, const std::uint8_t* p, std::size_t n, hal::TofFrame& out) override {
    if (!depth_) {
      ros2msg::decode(p, n, cloud_);
      ros2msg::TofOptions o;
      o.amplitude_max = amplitude_max_;
      if (fov_.hfov_deg > 0) o.intrinsics = &fov_.of(static_cast<int>(cloud_.width), static_cast<int>(cloud_.height));
      ros2msg::to_hal(cloud_, out, o);
      return true;
    }
    // depth + intensity: a pair has the same stamp (within 1 ms); the newest of each waits
    auto ns = [](const ros2msg::Time& t) { return std::int64_t(t.sec) * 1000000000 + t.nanosec; };
    if (which == 0) {
      ros2msg::decode(p, n, depth_img_);
      have_depth_ = true;
    } else {
      ros2msg::decode(p, n, intensity_img_);
      have_intensity_ = true;
    }
    if (!have_depth_) return false;
    if (with_intensity_ &&
        (!have_intensity_ || std::llabs(ns(depth_img_.header.stamp) - ns(intensity_img_.header.stamp)) > 1000000))
      return false;
    have_depth_ = have_intensity_ = false;
    if (depth_img_.width == 0 || depth_img_.height == 0) throw Malformed("sensor_msgs/msg/Image: empty depth image");
    ros2msg::to_hal(depth_img_, with_intensity_ ? &intensity_img_ : nullptr,
                    fov_.of(static_cast<int>(depth_img_.width), static_cast<int>(depth_img_.height)), out, amplitude_max_);
    return true;
  }

 private:
  bool depth_;
  float amplitude_max_;
  FovIntrinsics fov_;
  ros2msg::PointCloud2 cloud_;
  ros2msg::Image depth_img_, intensity_img_;
  bool with_intensity_ = false, have_depth_ = false, have_intensity_ = false;
};

}  // namespace

std::unique_ptr<hal::LaserScanner> make_laser(config::Reader& r, const std::string& role, const DdsOptionsFn& dds) {
  const std::string topic = read_topic(r, "topic", "/" + role + "/scan", "ROS topic (sensor_msgs/LaserScan)");
  Common c = read_common(r, role);
  r.finish();
  return std::make_unique<Laser>(std::move(c), topic, dds);
}

std::unique_ptr<hal::OdometrySource> make_odometry(config::Reader& r, const std::string& role, const DdsOptionsFn& dds) {
  const std::string topic = read_topic(r, "topic", "/odom", "ROS topic (nav_msgs/Odometry)");
  Common c = read_common(r, role);
  r.finish();
  return std::make_unique<Odometry>(std::move(c), topic, dds);
}

std::unique_ptr<hal::ColourCamera> make_colour(config::Reader& r, const std::string& role, const DdsOptionsFn& dds) {
  const std::string format = r.get_string("format", "image",
                                          "image (sensor_msgs/Image: bgr8, rgb8, bgra8, rgba8, mono8) or compressed "
                                          "(sensor_msgs/CompressedImage: JPEG, PNG)",
                                          {"image", "compressed"});
  const bool compressed = format == "compressed";
  const std::string topic = read_topic(r, "topic", compressed ? "/camera/color/image_raw/compressed" : "/camera/color/image_raw",
                                       "ROS topic of the colour images");
  const double hfov = r.get_double("hfov_deg", 69.0, 1.0, 179.0, "deg",
                                   "horizontal field of view (pinhole intrinsics; CameraInfo is not read)");
  Common c = read_common(r, role);
  r.finish();
  return std::make_unique<Colour>(std::move(c), compressed, topic, hfov, dds);
}

std::unique_ptr<hal::TofCamera> make_tof(config::Reader& r, const std::string& role, const DdsOptionsFn& dds) {
  const std::string format = r.get_string("format", "points",
                                          "points (sensor_msgs/PointCloud2, organised, x y z [intensity]) or depth "
                                          "(a depth sensor_msgs/Image, 32FC1 m or 16UC1 mm, + an intensity Image)",
                                          {"points", "depth"});
  const bool depth = format == "depth";
  const std::string topic = read_topic(r, "topic", depth ? "/camera/depth/image_rect_raw" : "/camera/depth/points",
                                       "ROS topic of the clouds or depth images");
  std::string intensity;
  if (depth) {
    intensity = r.get_string("intensity_topic", "/camera/infra1/image_rect_raw",
                             "ROS topic of the intensity images paired with the depth images by stamp (\"\": none, "
                             "amplitude 0)");
    if (!intensity.empty() && (intensity[0] != '/' || intensity.back() == '/'))
      r.fail("intensity_topic", "'" + intensity + "' is not an absolute ROS topic name (/name)");
  }
  const double hfov = r.get_double("hfov_deg", 0.0, 0.0, 179.0, "deg",
                                   "horizontal field of view (pinhole intrinsics); 0 = fitted to the cloud (points "
                                   "only)");
  if (depth && hfov <= 0) r.fail("hfov_deg", "format: depth needs the camera's horizontal field of view");
  const double amax = r.get_double("amplitude_max", 1.0, 1e-6, 1e9, "",
                                   "intensity value of full amplitude (hal::TofFrame::amplitude_max)");
  Common c = read_common(r, role);
  r.finish();
  return std::make_unique<Tof>(std::move(c), depth, topic, intensity, hfov, static_cast<float>(amax), dds);
}

}  // namespace att::ros2in
