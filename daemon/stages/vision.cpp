#include "daemon/stages/vision.hpp"

namespace att::daemon {

VisionStage::VisionStage(Edges edges, Params& params, std::unique_ptr<core::verify::Verifier> verifier,
                         const hal::RobotGeometry& geometry)
    : e_(edges), params_(params), verifier_(std::move(verifier)), geometry_(geometry) {}

void VisionStage::run(const std::atomic<bool>& stop, LoopStats& ls) {
  while (!stop.load(std::memory_order_relaxed)) {
    e_.wake.wait(std::chrono::milliseconds(100));
    const hal::Time t0 = hal::Clock::now();
    ls.beat(t0);
    step(t0);
    ls.loop_done(hal::Clock::now() - t0);
  }
}

void VisionStage::step(hal::Time now) {
  if (!e_.colour) return;
  hal::ColourImage* img = e_.colour->pop();
  if (!img) return;
  seen_.clear();
  for (const auto& t : e_.tracks.latest()) {
    if (t.stamp - t.last_detected <= kVerifyDetectedWithin) seen_.push_back(t);
  }
  const double rate = params_.latest().rate_hz;
  const bool due = rate <= 0 || now - last_run_ >= hal::from_seconds(1.0 / rate);
  if (verifier_ && !seen_.empty() && due) {
    last_run_ = now;
    stats_.verifier_runs.fetch_add(1, std::memory_order_relaxed);
    const auto q = e_.joints.at(img->header.stamp);
    verifier_->process(*img, geometry_.base_to_colour_optical(q ? *q : std::array<double, hal::kJointCount>{}), seen_,
                       found_);
    for (const auto& v : found_) e_.verifications.push({v.track_id, img->header.stamp, v.face_height_m});
  }
  e_.colour->release();
}

}  // namespace att::daemon
