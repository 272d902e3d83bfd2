#include "daemon/stages/gesture.hpp"

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <optional>

namespace att::daemon {

namespace {

constexpr double kGestureRange_m = 4.0;
constexpr hal::Duration kGestureMinAge = std::chrono::seconds(1);
constexpr double kGestureMinDetectionRate = 0.25;

std::vector<core::pointing::Target> pointing_targets(const std::vector<Target>& t) {
  std::vector<core::pointing::Target> out;
  for (const auto& x : t) out.push_back({x.name, x.position_m});
  return out;
}

/// Track nearest to a point (odom, xy), for naming the gesturing person.
std::uint32_t nearest_track(const core::people::Tracks& tracks, const Eigen::Vector3d& p) {
  std::uint32_t id = 0;
  double best = 1.0;  // m: farther than this is nobody's gesture
  for (const auto& t : tracks) {
    const double d = (t.position_odom_m - p.head<2>()).norm();
    if (d < best) best = d, id = t.id;
  }
  return id;
}

}  // namespace

bool worth_gestures(const core::people::Track& t) {
  if (t.position_base_m.norm() >= kGestureRange_m) return false;
  if (t.state == core::people::TrackState::kVerified) return true;
  return t.stamp - t.first_seen >= kGestureMinAge && t.detection_rate >= kGestureMinDetectionRate;
}

GestureStage::GestureStage(Edges edges, Params& params, Config config,
                           std::unique_ptr<core::pointing::PointingPipeline> pointing,
                           std::unique_ptr<core::showing::ShowingPipeline> showing)
    : e_(edges), params_(params), c_(std::move(config)), pointing_(std::move(pointing)), showing_(std::move(showing)) {
  tg_ = c_.targets;
  ptg_ = pointing_targets(tg_);
  if (pointing_) pointing_->set_targets(ptg_);
  colour_latest_.bgr.reserve(c_.max_image_pixels * 3);
}

namespace {
/// Writes a debug view under a hidden name beside path (same extension, for the encoder)
/// and renames it into place, so that whoever watches the directory never opens a PNG
/// half written.
template <class Write>
bool write_atomically(const std::string& path, Write&& write) {
  const std::filesystem::path final_path(path);
  const std::filesystem::path tmp = final_path.parent_path() / ("." + final_path.filename().string());
  bool ok = false;
  try {
    ok = write(tmp.string());
  } catch (const cv::Exception&) {
  }
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, final_path, ec);
  if (!ok || ec) std::filesystem::remove(tmp, ec);
  return ok && !ec;
}
}  // namespace

/// --debug-dir file for one gesture event: <dir>/<kind>-<stamp s>-p<person>.png
std::string GestureStage::debug_path(const char* kind, hal::Time stamp, std::uint32_t person) const {
  char name[96];
  std::snprintf(name, sizeof name, "%s-%.3f-p%u.png", kind, hal::to_seconds(stamp), static_cast<unsigned>(person));
  return (std::filesystem::path(c_.debug_dir) / name).string();
}

void GestureStage::run(const std::atomic<bool>& stop, LoopStats& ls) {
  while (!stop.load(std::memory_order_relaxed)) {
    e_.wake.wait(std::chrono::milliseconds(50));
    const hal::Time t0 = hal::Clock::now();
    ls.beat(t0);
    step(t0);
    ls.loop_done(hal::Clock::now() - t0);
  }
}

void GestureStage::step(hal::Time now) {
  if (e_.targets.take(tg_)) {
    ptg_ = pointing_targets(tg_);
    if (pointing_) pointing_->set_targets(ptg_);
  }
  // live parameters: a rebuilt showing stage (between frames; the old one is freed here)
  if (e_.showing.take(next_showing_) && next_showing_) {
    showing_ = std::move(next_showing_);
    stats_.showing_swaps.fetch_add(1, std::memory_order_relaxed);
  }
  if (e_.colour) {
    if (hal::ColourImage* c = e_.colour->pop()) {
      colour_latest_ = *c;  // copy-assign into reserved buffers
      have_colour_ = true;
      e_.colour->release();
    }
  }
  hal::TofFrame* f = e_.tof ? e_.tof->pop() : nullptr;
  if (!f) return;
  bool someone_near = false;
  for (const auto& t : e_.tracks.latest()) someone_near = someone_near || worth_gestures(t);
  if (!someone_near) {
    e_.tof->release();
    if (focus_.active) {
      focus_.active = false;
      e_.focus.write(focus_);
    }
    return;
  }
  process(*f, now);
  e_.tof->release();
}

void GestureStage::process(hal::TofFrame& frame, hal::Time t0) {
  const hal::TofFrame* f = &frame;
  stats_.frames.fetch_add(1, std::memory_order_relaxed);
  const auto jq = e_.joints.at(f->header.stamp);
  const auto q = jq ? *jq : std::array<double, hal::kJointCount>{};
  const Eigen::Isometry3d odom_T_base = hal::odom_to_base(e_.odometry.latest());
  const Eigen::Isometry3d base_T_tof = c_.geometry.base_to_tof_optical(q);
  const Eigen::Isometry3d odom_T_tof = odom_T_base * base_T_tof;
  const core::people::Tracks& tracks = e_.tracks.latest();
  std::optional<Eigen::Vector3d> head_odom;
  bool pointing_arm = false;
  Eigen::Vector3d hand_odom = Eigen::Vector3d::Zero();
  if (pointing_) {
    auto g = pointing_->process(*f, odom_T_tof);
    const core::pointing::FrameResult& fr = pointing_->last();
    if (fr.head.valid && !fr.head.stale) head_odom = fr.odom_T_optical * fr.head.centroid.cast<double>();
    if (fr.arm_ok && fr.observation.features.valid) {
      pointing_arm = true;
      hand_odom = fr.observation.hand_m;
      head_odom = fr.observation.head_m;
    }
    if (g) {
      Event e;
      e.kind = EventKind::kPointing;
      e.stamp = g->stamp;
      e.person_id = nearest_track(tracks, g->head_m);
      // matched here with the live max. distance (pointing.target.max_distance_m)
      const auto& ray = c_.use_eye_hand ? g->eye_hand : g->elbow_hand;
      const core::pointing::TargetMatch m =
          core::pointing::match_target(ray, ptg_, params_.latest().pointing_max_target_m);
      e.name.set(m.name);  // "" = no target near the ray (target: null)
      for (const auto& t : tg_) {
        if (t.name == m.name) e.x_m = t.position_m.x(), e.y_m = t.position_m.y(), e.z_m = t.position_m.z();
      }
      e.distance_m = m.distance_m;
      e.angle_rad = m.angle_rad;
      e.score = m.found() ? 1 : 0;
      for (int i = 0; i < 3; ++i) {
        e.ray_origin[i] = g->eye_hand.origin_m[i];
        e.ray_dir[i] = g->eye_hand.direction[i];
        e.elbow_origin[i] = g->elbow_hand.origin_m[i];
        e.elbow_dir[i] = g->elbow_hand.direction[i];
      }
      e_.events.publish(e);
      if (!c_.debug_dir.empty()) {
        const std::string path = debug_path("pointing", e.stamp, e.person_id);
        if (write_atomically(path, [&](const std::string& p) { return pointing_->write_debug_png(p); }))
          spdlog::info("gesture: debug view {}", path);
        else spdlog::warn("gesture: could not write the debug view {}", path);
      }
    }
    if (spdlog::should_log(spdlog::level::debug) && t0 - last_debug_ > std::chrono::milliseconds(500)) {
      last_debug_ = t0;
      spdlog::debug("gesture: pointing head {} (face {}, tracked {}) body {} arm {} phase {} | showing {}",
                    fr.head.valid, fr.head.from_face, fr.head.frames_tracked, fr.body_ok, fr.arm_ok,
                    static_cast<int>(fr.phase), showing_ && showing_->gesture_in_progress());
    }
  }
  if (showing_) {
    const Eigen::Isometry3d tof_T_colour = base_T_tof.inverse() * c_.geometry.base_to_colour_optical(q);
    // the head the pointing stage found: the held object must be in front of it
    // (without it the face itself passes for a head-sized shown object)
    if (auto g = showing_->process(*f, have_colour_ ? &colour_latest_ : nullptr, odom_T_tof, tof_T_colour, head_odom)) {
      Event e;
      e.kind = EventKind::kShowing;
      e.stamp = g->stamp;
      e.person_id = nearest_track(tracks, g->position_odom_m);
      e.name.set(g->object);
      e.score = g->score;
      e.x_m = g->position_odom_m.x(), e.y_m = g->position_odom_m.y(), e.z_m = g->position_odom_m.z();
      for (int i = 0; i < 3; ++i) e.size_m[i] = g->size_m[i];
      e.distance_m = (odom_T_base.inverse() * g->position_odom_m).head<2>().norm();
      e_.events.publish(e);
      if (!c_.debug_dir.empty()) {
        const std::string path = debug_path("showing", e.stamp, e.person_id);
        const bool ok = write_atomically(path, [&](const std::string& p) { return cv::imwrite(p, showing_->debug_view()); });
        if (ok) spdlog::info("gesture: debug view {}", path);
        else spdlog::warn("gesture: could not write the debug view {}", path);
      }
    }
  }
  // the gaze keeps the face and the hand / object in the ToF view during a gesture
  const bool showing_now = showing_ && showing_->gesture_in_progress() && !showing_->gaze_points().empty();
  if (pointing_arm || showing_now) {
    focus_.active = true;
    focus_.hand_odom_m = pointing_arm ? hand_odom : showing_->gaze_points().back();
    if (!head_odom) {
      // no head from the ToF: the nearest track's face (height from verification)
      const std::uint32_t id = nearest_track(tracks, focus_.hand_odom_m);
      for (const auto& t : tracks) {
        if (t.id == id)
          head_odom = Eigen::Vector3d(t.position_odom_m.x(), t.position_odom_m.y(),
                                      t.face_height_m > 0 ? t.face_height_m : c_.default_head_height_m);
      }
    }
    focus_.head_odom_m = head_odom ? *head_odom : focus_.hand_odom_m;
    focus_.person = nearest_track(tracks, focus_.head_odom_m);
    focus_.until = f->header.stamp + kFocusHold;
    e_.focus.write(focus_);
    stats_.focus_frames.fetch_add(1, std::memory_order_relaxed);
  } else if (focus_.active && f->header.stamp > focus_.until) {
    focus_.active = false;
    e_.focus.write(focus_);
  }
}

}  // namespace att::daemon
