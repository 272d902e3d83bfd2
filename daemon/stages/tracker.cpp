#include "daemon/stages/tracker.hpp"

#include "hal/geometry.hpp"

namespace att::daemon {

TrackerStage::TrackerStage(Edges edges, Algorithms algorithms) : e_(std::move(edges)), a_(std::move(algorithms)) {
  legs_.reserve(64);
  torsos_.reserve(64);
  legs_base_.reserve(64);
  torsos_base_.reserve(64);
  out_.reserve(kMaxTracks);
  known_.reserve(kMaxTracks);
}

void TrackerStage::run(const std::atomic<bool>& stop, LoopStats& ls) {
  while (!stop.load(std::memory_order_relaxed)) {
    e_.wake.wait(std::chrono::milliseconds(50));
    const hal::Time t0 = hal::Clock::now();
    ls.beat(t0);
    step([] { return hal::Clock::now(); });
    ls.loop_done(hal::Clock::now() - t0);
  }
}

void TrackerStage::process(hal::LaserScan* lo, hal::LaserScan* hi) {
  const hal::Time t = lo && hi ? std::max(lo->header.stamp, hi->header.stamp) : lo ? lo->header.stamp
                                                                                   : hi->header.stamp;
  legs_base_.clear();
  torsos_base_.clear();
  if (lo && a_.legs) {
    legs_ = a_.legs->detect(*lo);
    core::tracking::to_base(legs_, a_.base_T_low, legs_base_);
  }
  if (hi) {
    torsos_ = a_.torso.detect(*hi);
    core::tracking::to_base(torsos_, a_.base_T_high, torsos_base_);
  }
  // The leg scan itself is evidence too: a standing person whose legs the
  // classifier misses still returns points, and free space removes a stale track.
  a_.tracker.set_leg_scan(lo, a_.base_T_low);
  a_.tracker.update(t, odom_T_base_, legs_base_, torsos_base_);
  VerifiedTrack v;
  while (e_.verifications.pop(v)) a_.tracker.on_verified(v.id, v.stamp, v.face_height_m);
  if (e_.viewed.update()) a_.tracker.on_viewed(e_.viewed.read());
  a_.tracker.tracks(out_);
  publish_tracks(out_, t);
  ++updates_;
}

void TrackerStage::step(const std::function<hal::Time()>& clock) {
  if (e_.odom) {
    while (hal::Odometry* o = e_.odom->pop()) {
      odom_T_base_ = hal::odom_to_base(*o);
      e_.odom->release();
    }
  }
  auto* q_low = e_.low;
  auto* q_high = e_.high;
  for (;;) {
    if (!low_ && q_low && (low_ = q_low->pop())) low_pub_ = q_low->published_at();
    if (!high_ && q_high && (high_ = q_high->pop())) high_pub_ = q_high->published_at();
    if (!low_ && !high_) break;
    const hal::Time now = clock();
    if (low_ && high_) {
      const auto dt = low_->header.stamp - high_->header.stamp;
      if (dt < kPairWindow && dt > -kPairWindow) {
        process(low_, high_);
        q_low->release(), q_high->release();
        low_ = high_ = nullptr;
      } else if (dt < hal::Duration::zero()) {
        process(low_, nullptr);
        q_low->release();
        low_ = nullptr;
      } else {
        process(nullptr, high_);
        q_high->release();
        high_ = nullptr;
      }
    } else if (low_ && (!q_high || now - low_pub_ > kMergeWait)) {
      process(low_, nullptr);
      q_low->release();
      low_ = nullptr;
    } else if (high_ && (!q_low || now - high_pub_ > kMergeWait)) {
      process(nullptr, high_);
      q_high->release();
      high_ = nullptr;
    } else {
      break;  // wait for the other laser
    }
  }
}

void TrackerStage::publish_tracks(const core::people::Tracks& tracks, hal::Time t) {
  for (auto& k : known_) k.seen = false;
  for (const auto& tr : tracks) {
    Known* k = nullptr;
    for (auto& x : known_) {
      if (x.id == tr.id) k = &x;
    }
    Event e;
    e.stamp = t;
    e.person_id = tr.id;
    e.x_m = tr.position_odom_m.x();
    e.y_m = tr.position_odom_m.y();
    e.vx_m_s = tr.velocity_odom_m_s.x();
    e.vy_m_s = tr.velocity_odom_m_s.y();
    if (!k) {
      if (known_.size() < kMaxTracks) {
        known_.push_back({tr.id, tr.state, tr.position_odom_m, tr.velocity_odom_m_s, t, true});
        e.kind = EventKind::kPersonAppeared;
        e_.events.publish(e);
        if (tr.state == core::people::TrackState::kVerified) {
          e.kind = EventKind::kPersonVerified;
          e_.events.publish(e);
        }
      }
      continue;
    }
    k->seen = true;
    k->pos = tr.position_odom_m;
    k->vel = tr.velocity_odom_m_s;
    k->stamp = t;
    if (k->state != tr.state && tr.state == core::people::TrackState::kVerified) {
      e.kind = EventKind::kPersonVerified;
      e_.events.publish(e);
    }
    k->state = tr.state;
  }
  for (const auto& k : known_) {
    if (k.seen) continue;
    Event e;
    e.kind = EventKind::kPersonLost;
    e.stamp = t;
    e.person_id = k.id;
    e.x_m = k.pos.x();
    e.y_m = k.pos.y();
    e_.events.publish(e);
  }
  std::erase_if(known_, [](const Known& k) { return !k.seen; });
  for (auto* box : e_.tracks) {
    box->write_buffer() = tracks;
    box->publish();
  }
  if (e_.tracks_out) e_.tracks_out->publish(tracks);
}

}  // namespace att::daemon
