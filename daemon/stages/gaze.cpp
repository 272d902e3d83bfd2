#include "daemon/stages/gaze.hpp"

#include "hal/geometry.hpp"

namespace att::daemon {

GazeStage::GazeStage(Edges edges, Params& params, core::gaze::GazeScheduler scheduler, std::chrono::milliseconds period)
    : e_(edges), params_(params), gaze_(std::move(scheduler)), period_(period) {}

void GazeStage::run(const std::atomic<bool>& stop, LoopStats& ls) {
  PeriodicTimer timer(period_);
  while (!stop.load(std::memory_order_relaxed)) {
    const hal::Time now = hal::Clock::now();
    ls.beat(now);
    step(now);
    ls.loop_done(hal::Clock::now() - now);
    timer.wait(ls);
  }
}

core::gaze::GazeDecision GazeStage::step(hal::Time now) {
  if (params_.update()) gaze_.set_params(params_.read());
  LookAt la;
  while (e_.look_at.pop(la)) {
    const hal::Time until = now + hal::from_seconds(la.duration_s);
    if (la.kind == LookAt::Kind::kCancel) gaze_.cancel_look_at();
    else if (la.kind == LookAt::Kind::kPerson) gaze_.look_at_person(la.person, until);
    else gaze_.look_at_point(Eigen::Vector3d(la.point[0], la.point[1], la.point[2]), until);
  }
  const core::people::Tracks& tracks = e_.tracks.latest();
  const hal::Odometry& odom = e_.odometry.latest();
  const hal::JointStates& js = e_.joints.latest();
  // gesture focus (odom points, re-expressed in base every step: the robot may move)
  const GestureFocus& f = e_.focus.latest();
  if (f.active && now < f.until) {
    const Eigen::Isometry3d base_T_odom = hal::odom_to_base(odom).inverse();
    gaze_.attend_gesture(base_T_odom * f.head_odom_m, base_T_odom * f.hand_odom_m, f.until);
    focus_on_ = true;
  } else if (focus_on_) {
    gaze_.clear_gesture_focus();
    focus_on_ = false;
  }
  const core::gaze::GazeDecision d = gaze_.update(now, tracks, js.position_rad, hal::odom_to_base(odom));
  if (d.viewed) e_.viewed.write(*d.viewed);
  if (d.mode == core::gaze::GazeDecision::Mode::kGesture)
    stats_.gesture_steps.fetch_add(1, std::memory_order_relaxed);
  hal::JointCommand& cmd = e_.command.write_buffer();
  cmd = d.command;
  cmd.header.stamp = now;
  e_.command.publish();
  return d;
}

}  // namespace att::daemon
