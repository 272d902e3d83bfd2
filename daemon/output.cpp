#include "daemon/output.hpp"

#include <stdexcept>

namespace att::daemon {

const char* to_string(Topic t) {
  switch (t) {
    case Topic::kEvents: return "events";
    case Topic::kTracks: return "tracks";
    case Topic::kOdometry: return "odometry";
    case Topic::kJoints: return "joints";
    case Topic::kScanLow: return "scan_low";
    case Topic::kScanHigh: return "scan_high";
    case Topic::kTof: return "tof";
    case Topic::kColour: return "colour";
    case Topic::kOdometryAll: return "odometry_all";
    case Topic::kJointsAll: return "joints_all";
    case Topic::kCount: break;
  }
  return "?";
}

void SinkPort::drain_events(const std::function<void(const Event&)>& f) {
  pending_.clear();
  Event e;
  for (auto& r : event_rings_) {
    while (r->pop(e)) pending_.push_back(e);
  }
  std::sort(pending_.begin(), pending_.end(), [](const Event& a, const Event& b) { return a.seq < b.seq; });
  for (const Event& x : pending_) f(x);
}

std::vector<SinkPort::TopicCounters> SinkPort::counters() const {
  std::vector<TopicCounters> out;
  if (consumes(Topic::kEvents)) {
    TopicCounters c{Topic::kEvents};
    for (const auto& r : event_rings_) {
      const QueueCounters q = r->counters();
      c.published += q.pushed + q.dropped;
      c.dropped += q.dropped;
    }
    out.push_back(c);
  }
  auto latest = [&](Topic t, const auto& edge) {
    if (edge) out.push_back({t, edge->published(), 0, edge->missed()});
  };
  latest(Topic::kTracks, tracks_);
  latest(Topic::kOdometry, odom_);
  latest(Topic::kJoints, joints_);
  auto samples = [&](Topic t, const auto& q) {
    if (!q) return;
    const QueueCounters c = q->counters();
    out.push_back({t, c.pushed + c.dropped, c.dropped, c.skipped});
  };
  samples(Topic::kScanLow, low_);
  samples(Topic::kScanHigh, high_);
  samples(Topic::kTof, tof_);
  samples(Topic::kColour, colour_);
  samples(Topic::kOdometryAll, odom_all_);
  samples(Topic::kJointsAll, joints_all_);
  return out;
}

QueueCounters SinkPort::event_counters(const std::string& source) const {
  for (std::size_t i = 0; i < event_sources_.size(); ++i) {
    if (event_sources_[i] == source) return event_rings_[i]->counters();
  }
  return {};
}

SinkPort& OutputStream::add_sink(const std::string& name, Topics consumes, std::size_t sample_depth) {
  if (!sources_.empty()) throw std::logic_error("output: sink '" + name + "' added after the event sources");
  for (const auto& s : sinks_) {
    if (s->name() == name) throw std::logic_error("output: two sinks named '" + name + "'");
  }
  auto& s = *sinks_.emplace_back(new SinkPort(name, consumes));
  const std::size_t beams = depths_.max_laser_beams, px = depths_.max_image_pixels;
  auto scan_init = [beams](hal::LaserScan& x) {
    x.ranges_m.reserve(beams);
    x.intensities.reserve(beams);
  };
  if (s.consumes(Topic::kTracks)) {
    core::people::Tracks empty;
    empty.reserve(64);
    s.tracks_ = std::make_unique<LatestEdge<core::people::Tracks>>(empty);
    tracks_.boxes_.push_back(s.tracks_.get());
  }
  if (s.consumes(Topic::kOdometry)) {
    s.odom_ = std::make_unique<LatestEdge<hal::Odometry>>(hal::Odometry{});
    odom_.boxes_.push_back(s.odom_.get());
  }
  if (s.consumes(Topic::kJoints)) {
    s.joints_ = std::make_unique<LatestEdge<hal::JointStates>>(hal::JointStates{});
    joints_.boxes_.push_back(s.joints_.get());
  }
  const auto policy = OverflowPolicy::kDropNewest;
  const std::size_t depth = sample_depth > 0 ? sample_depth : depths_.samples;
  if (s.consumes(Topic::kScanLow)) {
    s.low_ = std::make_unique<SampleQueue<hal::LaserScan>>("laser_low->" + name, depth, policy, scan_init,
                                                           &s.bell_);
    low_.queues_.push_back(s.low_.get());
  }
  if (s.consumes(Topic::kScanHigh)) {
    s.high_ = std::make_unique<SampleQueue<hal::LaserScan>>("laser_high->" + name, depth, policy, scan_init,
                                                            &s.bell_);
    high_.queues_.push_back(s.high_.get());
  }
  if (s.consumes(Topic::kTof)) {
    s.tof_ = std::make_unique<SampleQueue<hal::TofFrame>>(
        "tof->" + name, depth, policy,
        [px](hal::TofFrame& f) {
          f.depth_m.reserve(px);
          f.amplitude.reserve(px);
        },
        &s.bell_);
    tof_.queues_.push_back(s.tof_.get());
  }
  if (s.consumes(Topic::kColour)) {
    s.colour_ = std::make_unique<SampleQueue<hal::ColourImage>>(
        "colour->" + name, depth, policy, [px](hal::ColourImage& c) { c.bgr.reserve(px * 3); }, &s.bell_);
    colour_.queues_.push_back(s.colour_.get());
  }
  if (s.consumes(Topic::kOdometryAll)) {
    s.odom_all_ = std::make_unique<SampleQueue<hal::Odometry>>("odometry->" + name, depths_.state_samples, policy,
                                                               std::function<void(hal::Odometry&)>{}, &s.bell_);
    odom_.queues_.push_back(s.odom_all_.get());
  }
  if (s.consumes(Topic::kJointsAll)) {
    s.joints_all_ = std::make_unique<SampleQueue<hal::JointStates>>(
        "joints->" + name, depths_.state_samples, policy, std::function<void(hal::JointStates&)>{}, &s.bell_);
    joints_.queues_.push_back(s.joints_all_.get());
  }
  return s;
}

EventOut& OutputStream::event_source(const std::string& source) {
  auto& out = *sources_.emplace_back(std::make_unique<EventOut>());
  out.source_ = source;
  out.seq_ = &seq_;
  for (auto& s : sinks_) {
    if (!s->consumes(Topic::kEvents)) continue;
    auto& ring = *s->event_rings_.emplace_back(std::make_unique<EventRing<Event>>(depths_.events, &s->bell_));
    s->event_sources_.push_back(source);
    out.rings_.push_back(&ring);
  }
  return out;
}

}  // namespace att::daemon
