#pragma once
// The daemon's output stream: what the stages publish for the consumers outside the
// real-time loops: the command socket, and the sinks of daemon/sinks/ (MCAP recording,
// the Foxglove live view, ROS 2). Each consumer runs on its own non-real-time thread.
//
// What a sink gets (it declares the topics it consumes when it is added, before the
// threads start; nothing is built for a topic nobody consumes):
//   kEvents    every perception and health event (person_*, pointing, showing,
//              driver_fault / driver_recovered, scenario_end) with its sequence number
//              Event::seq (1, 2, 3, ... per daemon run, assigned when published, so a
//              gap tells a sink it lost events). One bounded ring per (source, sink);
//              drain_events() hands them over in seq order.
//   kTracks    the tracker's tracks after every update (latest wins).
//   kOdometry  the newest odometry sample (latest wins).
//   kJoints    the newest joint states (latest wins).
//   kScanLow, kScanHigh, kTof, kColour  every sensor sample, copied into the sink's own
//              preallocated SampleQueue (no allocation on the driver thread once running;
//              vectors reserved to the configured maximum sizes).
//   kOdometryAll, kJointsAll  every odometry sample / joint state (not only the newest),
//              in a SampleQueue like the sensor samples (the recorder's full-rate copy).
// Driver health (per device state, reason, counters) is read from the daemon's driver
// slots by status-like callers; its transitions arrive as kEvents.
//
// Threading: each publishing edge has exactly one producer thread (a stage or a driver
// thread) and each sink port is read by exactly one sink thread. publish() never blocks:
// it pushes into every consuming sink's bounded edge and rings the sink's doorbell (one
// non-blocking write; a latest-wins topic rings only the sinks that asked, wake_on). It
// does not allocate once running: events are fixed-size records, samples are copied
// into slots reserved to the configured maximum sizes, and a tracks buffer grows once to
// the largest track list seen. Adding sinks is only allowed before the threads start.
//
// Overflow policy: a sink that falls behind loses data, counted per sink and topic,
// and never slows a producer: events and samples are dropped newest-first when the
// sink's ring / queue is full (`dropped`); a latest-wins topic counts the updates the
// sink never read (`missed`). `status` lists every sink with these counters.
#include <algorithm>
#include <array>
#include <atomic>
#include <bitset>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/people/track.hpp"
#include "daemon/events.hpp"
#include "daemon/queue.hpp"
#include "hal/types.hpp"

namespace att::daemon {

enum class Topic : std::uint8_t {
  kEvents, kTracks, kOdometry, kJoints, kScanLow, kScanHigh, kTof, kColour, kOdometryAll, kJointsAll, kCount
};
inline constexpr std::size_t kTopicCount = static_cast<std::size_t>(Topic::kCount);
using Topics = std::bitset<kTopicCount>;
const char* to_string(Topic t);
inline Topics topics(std::initializer_list<Topic> l) {
  Topics s;
  for (Topic t : l) s.set(static_cast<std::size_t>(t));
  return s;
}

/// Sizes of a sink's edges.
struct SinkDepths {
  std::size_t events = 256;   ///< per event source
  std::size_t samples = 4;    ///< per sample topic
  std::size_t state_samples = 64;  ///< kOdometryAll, kJointsAll (small samples, 50-100 Hz)
  std::size_t max_laser_beams = 1081;
  std::size_t max_image_pixels = 176 * 144;
};

/// Latest-wins edge for one sink, with the count of updates it never read. Each update
/// carries the steady-clock time it was published at (published_at(): when the sink's
/// value was handed over, for latency accounting). A sink that asked for it
/// (SinkPort::wake_on) has its doorbell rung on every publish (one non-blocking eventfd
/// write on the producer's thread, no lock, no allocation).
template <class T>
class LatestEdge {
 public:
  explicit LatestEdge(const T& initial) : box_(Slot{initial, {}}) {}
  // producer
  T& write_buffer() { return box_.write_buffer().value; }
  void publish() { publish(hal::Clock::now()); }
  void publish(hal::Time at) {
    box_.write_buffer().published = at;
    box_.publish();
    if (bell_) bell_->ring();
  }
  // sink
  bool update() {
    if (!box_.update()) return false;
    ++taken_;
    missed_.store(box_.writes() - taken_, std::memory_order_relaxed);
    return true;
  }
  const T& read() const { return box_.read().value; }
  /// When the value read() returns was published (epoch before the first update).
  hal::Time published_at() const { return box_.read().published; }
  std::uint64_t published() const { return box_.writes(); }
  std::uint64_t missed() const { return missed_.load(std::memory_order_relaxed); }
  bool wakes() const { return bell_ != nullptr; }

 private:
  friend class SinkPort;
  struct Slot {
    T value;
    hal::Time published;
  };
  LatestBox<Slot> box_;
  Doorbell* bell_ = nullptr;  // set before the threads start (SinkPort::wake_on)
  std::uint64_t taken_ = 0;
  std::atomic<std::uint64_t> missed_{0};
};

class OutputStream;

/// What one sink reads. Owned by the OutputStream; used by the sink's thread only
/// (the counters may be read from any thread).
class SinkPort {
 public:
  const std::string& name() const { return name_; }
  Topics consumes() const { return consumes_; }
  bool consumes(Topic t) const { return consumes_.test(static_cast<std::size_t>(t)); }
  /// Rung whenever an event or a sample arrives for this sink, and on every update of
  /// the latest-wins topics named in wake_on() (the others do not ring: read them when
  /// needed).
  Doorbell& bell() { return bell_; }
  /// Ring bell() on every update of these latest-wins topics too (kTracks, kOdometry,
  /// kJoints; consumed ones only, others are ignored). Call before the threads start
  /// (Sink::attach). For a sink that must act on an update at once (the ros2 sink's
  /// /people) instead of polling it; a 100 Hz topic then wakes the sink 100 times a second.
  void wake_on(Topics latest) {
    if (tracks_ && latest.test(static_cast<std::size_t>(Topic::kTracks))) tracks_->bell_ = &bell_;
    if (odom_ && latest.test(static_cast<std::size_t>(Topic::kOdometry))) odom_->bell_ = &bell_;
    if (joints_ && latest.test(static_cast<std::size_t>(Topic::kJoints))) joints_->bell_ = &bell_;
  }

  /// Every pending event, oldest seq first.
  void drain_events(const std::function<void(const Event&)>& f);
  /// Latest-wins topics; nullptr if not consumed.
  LatestEdge<core::people::Tracks>* tracks() { return tracks_.get(); }
  LatestEdge<hal::Odometry>* odometry() { return odom_.get(); }
  LatestEdge<hal::JointStates>* joints() { return joints_.get(); }
  /// Sample topics; nullptr if not consumed.
  SampleQueue<hal::LaserScan>* scans(Topic which) { return which == Topic::kScanLow ? low_.get() : high_.get(); }
  SampleQueue<hal::TofFrame>* tof() { return tof_.get(); }
  SampleQueue<hal::ColourImage>* colour() { return colour_.get(); }
  SampleQueue<hal::Odometry>* odometry_samples() { return odom_all_.get(); }
  SampleQueue<hal::JointStates>* joint_samples() { return joints_all_.get(); }

  struct TopicCounters {
    Topic topic;
    std::uint64_t published = 0;  ///< offered to this sink
    std::uint64_t dropped = 0;    ///< lost: ring / queue full (events, samples)
    std::uint64_t missed = 0;     ///< latest-wins updates never read
  };
  std::vector<TopicCounters> counters() const;
  /// Counters of the event ring from one source (zeros for an unknown source).
  QueueCounters event_counters(const std::string& source) const;

 private:
  friend class OutputStream;
  SinkPort(std::string name, Topics consumes) : name_(std::move(name)), consumes_(consumes) {}
  std::string name_;
  Topics consumes_;
  Doorbell bell_;
  std::vector<std::unique_ptr<EventRing<Event>>> event_rings_;  // one per event source
  std::vector<std::string> event_sources_;                      // their names
  std::vector<Event> pending_;                                  // drain buffer (sink thread)
  std::unique_ptr<LatestEdge<core::people::Tracks>> tracks_;
  std::unique_ptr<LatestEdge<hal::Odometry>> odom_;
  std::unique_ptr<LatestEdge<hal::JointStates>> joints_;
  std::unique_ptr<SampleQueue<hal::LaserScan>> low_, high_;
  std::unique_ptr<SampleQueue<hal::TofFrame>> tof_;
  std::unique_ptr<SampleQueue<hal::ColourImage>> colour_;
  std::unique_ptr<SampleQueue<hal::Odometry>> odom_all_;
  std::unique_ptr<SampleQueue<hal::JointStates>> joints_all_;
};

/// One producer's event edge into every sink consuming kEvents.
class EventOut {
 public:
  /// Producer thread: stamps e.seq and offers it to every sink (never blocks).
  void publish(Event e) {
    e.seq = seq_->fetch_add(1, std::memory_order_relaxed) + 1;
    for (auto* r : rings_) r->push(e);
  }
  const std::string& source() const { return source_; }

 private:
  friend class OutputStream;
  std::string source_;
  std::atomic<std::uint64_t>* seq_ = nullptr;
  std::vector<EventRing<Event>*> rings_;
};

/// Fan-out of one sample topic: the producer copies each sample into every consuming
/// sink's queue (copy-assign into a reserved slot) and rings its doorbell.
template <class T>
class SampleOut {
 public:
  bool wanted() const { return !queues_.empty(); }
  void publish(const T& s) {
    for (auto* q : queues_) {
      q->acquire() = s;
      q->publish();
    }
  }

 private:
  friend class OutputStream;
  std::vector<SampleQueue<T>*> queues_;
};

/// Fan-out of one latest-wins topic (and, for odometry and joints, of the sinks that
/// want every sample: kOdometryAll, kJointsAll).
template <class T>
class StateOut {
 public:
  void publish(const T& v) {
    const hal::Time at = boxes_.empty() ? hal::Time{} : hal::Clock::now();
    for (auto* b : boxes_) {
      b->write_buffer() = v;
      b->publish(at);
    }
    for (auto* q : queues_) {
      q->acquire() = v;
      q->publish();
    }
  }

 private:
  friend class OutputStream;
  std::vector<LatestEdge<T>*> boxes_;
  std::vector<SampleQueue<T>*> queues_;
};

/// The set of sinks and the publishing edges into them. Built before the threads start
/// (add_sink, then event_source for every producer); immutable while they run.
class OutputStream {
 public:
  explicit OutputStream(SinkDepths depths = {}) : depths_(depths) {}
  OutputStream(const OutputStream&) = delete;
  OutputStream& operator=(const OutputStream&) = delete;

  /// A sink and the topics it consumes. Call before event_source(). sample_depth: the
  /// samples each of its sample-topic queues (scans, ToF, colour) holds; 0 = the stream's
  /// SinkDepths::samples.
  SinkPort& add_sink(const std::string& name, Topics consumes, std::size_t sample_depth = 0);
  /// The event edge of one producer (one per producing thread).
  EventOut& event_source(const std::string& source);

  StateOut<core::people::Tracks>& tracks() { return tracks_; }
  StateOut<hal::Odometry>& odometry() { return odom_; }
  StateOut<hal::JointStates>& joints() { return joints_; }
  SampleOut<hal::LaserScan>& scans(Topic which) { return which == Topic::kScanLow ? low_ : high_; }
  SampleOut<hal::TofFrame>& tof() { return tof_; }
  SampleOut<hal::ColourImage>& colour() { return colour_; }

  const std::vector<std::unique_ptr<SinkPort>>& sinks() const { return sinks_; }
  std::uint64_t events_published() const { return seq_.load(std::memory_order_relaxed); }

 private:
  SinkDepths depths_;
  std::atomic<std::uint64_t> seq_{0};
  std::vector<std::unique_ptr<SinkPort>> sinks_;
  std::vector<std::unique_ptr<EventOut>> sources_;
  StateOut<core::people::Tracks> tracks_;
  StateOut<hal::Odometry> odom_;
  StateOut<hal::JointStates> joints_;
  SampleOut<hal::LaserScan> low_, high_;
  SampleOut<hal::TofFrame> tof_;
  SampleOut<hal::ColourImage> colour_;
};

}  // namespace att::daemon
