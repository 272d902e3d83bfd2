#include "core/gaze/gaze_scheduler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

using namespace att;
using namespace att::core::gaze;
using att::core::people::Track;
using att::core::people::TrackState;

namespace {
Track track(std::uint32_t id, double x, double y) {
  Track t;
  t.id = id;
  t.position_base_m = {x, y};
  t.position_odom_m = {x, y};
  return t;
}
hal::Time at(double s) { return hal::time_from_seconds(s); }
const std::array<double, 3> kZero{};
const Eigen::Isometry3d kI = Eigen::Isometry3d::Identity();
}  // namespace

TEST(GazeCriteria, AngleScore) {
  EXPECT_DOUBLE_EQ(angle_score(0.3, 0.3), 1.0);
  EXPECT_NEAR(angle_score(M_PI, 0.0), 0.0, 1e-12);
  EXPECT_NEAR(angle_score(M_PI / 2, 0.0), 0.5, 1e-12);
  EXPECT_NEAR(angle_score(3.0, -3.0), 1.0 - (2 * M_PI - 6.0) / M_PI, 1e-12);  // wraps
  EXPECT_GT(angle_score(0.1, 0.0), angle_score(0.5, 0.0));
}

TEST(GazeCriteria, CommunicationScore) {
  GazeParams p;
  EXPECT_DOUBLE_EQ(communication_score({p.comm_center_x_m, p.comm_center_y_m}, p), 1.0);
  EXPECT_DOUBLE_EQ(communication_score({p.comm_center_x_m + 0.5 * p.comm_radius_m, 0}, p), 1.0);
  const double near = communication_score({2.5, 0}, p), far = communication_score({5, 0}, p);
  EXPECT_LT(near, 1.0);
  EXPECT_LT(far, near);
  EXPECT_NEAR(communication_score({p.comm_center_x_m + p.comm_radius_m + p.comm_falloff_m, 0}, p), std::exp(-1.0), 1e-12);
}

TEST(GazeCriteria, VerificationScoreOnlyForVerified) {
  GazeParams p;
  p.target_verifications = 4;
  Track t = track(1, 1, 0);
  EXPECT_DOUBLE_EQ(verification_score(t, p), 0.0);  // candidate
  t.state = TrackState::kVerified;
  t.verifications = 1;
  EXPECT_DOUBLE_EQ(verification_score(t, p), 0.75);
  t.verifications = 4;
  EXPECT_DOUBLE_EQ(verification_score(t, p), 0.0);
  t.verifications = 9;
  EXPECT_DOUBLE_EQ(verification_score(t, p), 0.0);
}

TEST(GazeCriteria, UnviewedAndDiscount) {
  GazeParams p;
  p.discount_views = 2;
  Track t = track(1, 1, 0);
  EXPECT_DOUBLE_EQ(unviewed_score(t), 1.0);
  EXPECT_DOUBLE_EQ(discount_score(t, p), 0.0);
  t.times_viewed = 1;
  EXPECT_DOUBLE_EQ(unviewed_score(t), 0.0);
  EXPECT_DOUBLE_EQ(discount_score(t, p), 0.5);
  t.times_viewed = 5;
  EXPECT_DOUBLE_EQ(discount_score(t, p), 1.0);
  t.state = TrackState::kVerified;
  EXPECT_DOUBLE_EQ(discount_score(t, p), 0.0);
}

TEST(GazeScheduler, PrefersUnviewedTrack) {
  GazeScheduler g({}, hal::RobotGeometry{});
  Track a = track(1, 2, 0.2), b = track(2, 2, -0.2);
  a.times_viewed = 1;
  const auto d = g.update(at(0), {a, b}, kZero, kI);
  ASSERT_TRUE(d.target);
  EXPECT_EQ(*d.target, 2u);
  EXPECT_EQ(d.mode, GazeDecision::Mode::kScheduled);
}

TEST(GazeScheduler, PrefersTrackNearCurrentViewAndCommunicationRegion) {
  GazeScheduler g({}, hal::RobotGeometry{});
  // same distance, one straight ahead, one at 100 deg
  const auto d = g.update(at(0), {track(1, 2 * std::cos(1.75), 2 * std::sin(1.75)), track(2, 2, 0)}, kZero, kI);
  EXPECT_EQ(*d.target, 2u);
  // looking left: the left one wins when communication is not weighted
  GazeParams p;
  p.w_communication = 0;
  GazeScheduler g2(p, hal::RobotGeometry{});
  const auto d2 = g2.update(at(0), {track(1, 2 * std::cos(1.2), 2 * std::sin(1.2)), track(2, 2, 0)}, {0.6, 0.6, 0}, kI);
  EXPECT_EQ(*d2.target, 1u);
}

TEST(GazeScheduler, DiscountsOftenViewedCandidates) {
  GazeParams p;
  p.w_unviewed = 0;
  GazeScheduler g(p, hal::RobotGeometry{});
  Track a = track(1, 2, 0.1), b = track(2, 2, -0.1);
  a.times_viewed = 5;  // never verified
  b.times_viewed = 1;
  EXPECT_EQ(*g.update(at(0), {a, b}, kZero, kI).target, 2u);
}

TEST(GazeScheduler, VerifiedBelowTargetBeatsFullyVerified) {
  GazeScheduler g({}, hal::RobotGeometry{});
  Track a = track(1, 2, 0.1), b = track(2, 2, -0.1);
  a.state = b.state = TrackState::kVerified;
  a.times_viewed = b.times_viewed = 2;
  a.verifications = 10;
  b.verifications = 1;
  EXPECT_EQ(*g.update(at(0), {a, b}, kZero, kI).target, 2u);
}

TEST(GazeScheduler, DwellThenReportsViewAndReselects) {
  GazeScheduler g({}, hal::RobotGeometry{});
  Track a = track(1, 2, 0.3), b = track(2, 2, -0.3);
  auto d = g.update(at(0), {a, b}, kZero, kI);
  const auto first = *d.target;
  EXPECT_FALSE(d.viewed);
  d = g.update(at(0.5), {a, b}, kZero, kI);
  EXPECT_EQ(*d.target, first);
  EXPECT_FALSE(d.viewed);
  d = g.update(at(1.1), {a, b}, kZero, kI);
  ASSERT_TRUE(d.viewed);
  EXPECT_EQ(*d.viewed, first);
  EXPECT_NE(*d.target, first);  // the other, unviewed one now
}

TEST(GazeScheduler, JointCommandWithinLimitsAndAimsAtFace) {
  hal::RobotGeometry geo;
  GazeScheduler g({}, geo);
  Track behind = track(1, -2, 0.1);  // almost behind the robot
  const auto d = g.update(at(0), {behind}, kZero, kI);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_GE(d.command.target_rad[j], geo.limits[j].min_rad);
    EXPECT_LE(d.command.target_rad[j], geo.limits[j].max_rad);
    EXPECT_GT(d.command.max_velocity_rad_s[j], 0);
  }
  EXPECT_NEAR(std::abs(d.command.target_rad[0] + d.command.target_rad[1]), geo.limits[0].max_rad + geo.limits[1].max_rad,
              0.6);
  // a tall person close by: look up (negative tilt); a short one far away: slightly down
  Track tall = track(2, 1.0, 0);
  tall.face_height_m = 1.9;
  GazeScheduler g2({}, geo);
  const auto up = g2.update(at(0), {tall}, kZero, kI);
  EXPECT_LT(up.command.target_rad[2], 0.0);
  EXPECT_NEAR(up.command.target_rad[0] + up.command.target_rad[1], 0.0, 1e-9);
  Track child = track(3, 3.0, 0);
  child.face_height_m = 1.1;
  GazeScheduler g3({}, geo);
  EXPECT_GT(g3.update(at(0), {child}, kZero, kI).command.target_rad[2], 0.0);
  // default head height when the face height is unknown
  const auto a = g3.aim({3.0, 0, GazeParams{}.default_head_height_m});
  GazeScheduler g4({}, geo);
  EXPECT_NEAR(g4.update(at(0), {track(4, 3.0, 0)}, kZero, kI).command.target_rad[2], a[2], 1e-12);
}

TEST(GazeScheduler, LookAtOverridesAndExpires) {
  GazeScheduler g({}, hal::RobotGeometry{});
  const Track a = track(1, 2, 1.0), b = track(2, 2, -1.0);
  g.look_at_person(1, at(5));
  auto d = g.update(at(0), {a, b}, kZero, kI);
  EXPECT_EQ(d.mode, GazeDecision::Mode::kLookAtPerson);
  EXPECT_EQ(*d.target, 1u);
  EXPECT_GT(d.command.target_rad[0] + d.command.target_rad[1], 0.3);
  // point in odom; the robot has turned by 90 deg: point ahead in odom is to the right in base
  Eigen::Isometry3d odom_T_base = Eigen::Isometry3d::Identity();
  odom_T_base.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  g.look_at_point({3, 0, 1.0}, at(6));
  d = g.update(at(1), {a, b}, kZero, odom_T_base);
  EXPECT_EQ(d.mode, GazeDecision::Mode::kLookAtPoint);
  EXPECT_NEAR(d.command.target_rad[0] + d.command.target_rad[1], -M_PI / 2, 1e-6);
  d = g.update(at(7), {a, b}, kZero, kI);
  EXPECT_EQ(d.mode, GazeDecision::Mode::kScheduled);
}

TEST(GazeScheduler, GestureModeKeepsFaceAndHandInToFView) {
  GazeParams p;
  GazeScheduler g(p, hal::RobotGeometry{});
  const Eigen::Vector3d face(1.5, 0.3, 1.6), hand(1.2, -0.2, 1.1);
  g.set_gesture_focus({face, hand}, at(3));
  const auto d = g.update(at(0), {track(1, 1.5, 0.3)}, kZero, kI);
  EXPECT_EQ(d.mode, GazeDecision::Mode::kGesture);
  const double view_yaw = d.command.target_rad[0] + d.command.target_rad[1];
  const double view_tilt = d.command.target_rad[2];
  const std::array<double, 3> z{};
  hal::RobotGeometry geo;
  const Eigen::Vector3d h = geo.base_to_head(z).translation();
  for (const Eigen::Vector3d& pt : {face, hand}) {
    const Eigen::Vector3d r = pt - h;
    const double yaw = std::atan2(r.y(), r.x()), tilt = std::atan2(-r.z(), r.head<2>().norm());
    EXPECT_LT(std::abs(yaw - view_yaw), 0.5 * p.tof_hfov_rad);
    EXPECT_LT(std::abs(tilt - view_tilt), 0.5 * p.tof_vfov_rad);
  }
  // look_at still takes precedence over gesture mode
  g.look_at_person(1, at(2));
  EXPECT_EQ(g.update(at(1), {track(1, 1.5, 0.3)}, kZero, kI).mode, GazeDecision::Mode::kLookAtPerson);
  // after expiry: back to the schedule
  EXPECT_EQ(g.update(at(4), {track(1, 1.5, 0.3)}, kZero, kI).mode, GazeDecision::Mode::kScheduled);
}

namespace {
/// Angles (right, down) of a base point in the ToF image at joints q; nullopt if behind.
std::optional<Eigen::Vector2d> tof_angles(const hal::RobotGeometry& geo, const std::array<double, 3>& q,
                                          const Eigen::Vector3d& p_base) {
  const Eigen::Vector3d o = geo.base_to_tof_optical(q).inverse() * p_base;
  if (o.z() <= 0) return std::nullopt;
  return Eigen::Vector2d(std::atan2(o.x(), o.z()), std::atan2(o.y(), o.z()));
}
}  // namespace

TEST(GazeScheduler, AttendGestureKeepsHeadAndHandInsideTheRealToFImage) {
  // A person close to the robot, off to the left, pointing low to her right: the span is
  // large enough that aiming from the neck instead of the camera leaves a point outside
  // the margin; the command is checked through the real camera pose.
  GazeParams p;
  hal::RobotGeometry geo;
  GazeScheduler g(p, geo);
  const Eigen::Vector3d head(0.9, 0.35, 1.62), hand(0.7, -0.05, 1.35);
  g.attend_gesture(head, hand, at(2));
  EXPECT_TRUE(g.gesture_focus_active(at(1)));
  const auto d = g.update(at(0), {track(1, 0.9, 0.35)}, kZero, kI);
  ASSERT_EQ(d.mode, GazeDecision::Mode::kGesture);
  const double hx = 0.5 * p.tof_hfov_rad - p.fov_margin_rad, hy = 0.5 * p.tof_vfov_rad - p.fov_margin_rad;
  for (const Eigen::Vector3d& pt : {head, hand}) {
    const auto a = tof_angles(geo, d.command.target_rad, pt);
    ASSERT_TRUE(a);
    EXPECT_LE(std::abs(a->x()), hx + 1e-3) << pt.transpose();
    EXPECT_LE(std::abs(a->y()), hy + 1e-3) << pt.transpose();
  }
  // both fit: they are centred (equal and opposite vertical angles)
  const auto ah = tof_angles(geo, d.command.target_rad, head), ad = tof_angles(geo, d.command.target_rad, hand);
  EXPECT_NEAR(ah->y() + ad->y(), 0.0, 0.003);
  EXPECT_NEAR(ah->x() + ad->x(), 0.0, 0.003);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_GE(d.command.target_rad[j], geo.limits[j].min_rad);
    EXPECT_LE(d.command.target_rad[j], geo.limits[j].max_rad);
  }
  EXPECT_FALSE(g.gesture_focus_active(at(2)));
  EXPECT_EQ(g.update(at(3), {track(1, 0.9, 0.35)}, kZero, kI).mode, GazeDecision::Mode::kScheduled);
}

TEST(GazeScheduler, AttendGestureKeepsTheHeadWhenBothCannotFit) {
  GazeParams p;
  hal::RobotGeometry geo;
  GazeScheduler g(p, geo);
  // hand far below the face at arm's length: more than the vertical field of view apart
  const Eigen::Vector3d head(0.9, 0.0, 1.85), hand(0.6, 0.0, 0.55);
  g.attend_gesture(head, hand, at(2));
  const auto d = g.update(at(0), {}, kZero, kI);
  const double hy = 0.5 * p.tof_vfov_rad - p.fov_margin_rad;
  const auto ah = tof_angles(geo, d.command.target_rad, head);
  ASSERT_TRUE(ah);
  EXPECT_LE(std::abs(ah->y()), hy + 1e-3);
  EXPECT_LE(std::abs(ah->x()), 1e-3);
  const auto ad = tof_angles(geo, d.command.target_rad, hand);
  ASSERT_TRUE(ad);
  EXPECT_GT(ad->y(), hy);  // the hand is the one left out (below)
  // far to the side and low: the command saturates within the joint limits
  g.attend_gesture({-0.2, 1.5, 1.6}, {0.2, 0.4, 0.2}, at(5));
  const auto s = g.update(at(1), {}, kZero, kI);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_GE(s.command.target_rad[j], geo.limits[j].min_rad);
    EXPECT_LE(s.command.target_rad[j], geo.limits[j].max_rad);
  }
}

TEST(GazeScheduler, SetParamsChangesTheWeights) {
  const Track near_comm = track(1, 1.0, 0.0), far_side = track(2, 3.0, 2.5);
  GazeScheduler g({}, hal::RobotGeometry{});
  EXPECT_EQ(*g.update(at(0), {near_comm, far_side}, kZero, kI).target, 1u);
  // live change: the angle criterion off, the communication region moved to track 2
  GazeParams p;
  p.w_angle = 0;
  p.comm_center_x_m = 3.0;
  p.comm_center_y_m = 2.5;
  GazeScheduler h({}, hal::RobotGeometry{});
  h.set_params(p);
  EXPECT_DOUBLE_EQ(h.params().w_angle, 0);
  EXPECT_EQ(*h.update(at(0), {near_comm, far_side}, kZero, kI).target, 2u);
}

TEST(GazeScheduler, IdleWithoutTracks) {
  GazeScheduler g({}, hal::RobotGeometry{});
  const auto d = g.update(at(0), {}, kZero, kI);
  EXPECT_EQ(d.mode, GazeDecision::Mode::kIdle);
  EXPECT_FALSE(d.target);
  EXPECT_NEAR(d.command.target_rad[0], 0, 1e-12);
  EXPECT_NEAR(d.command.target_rad[1], 0, 1e-12);
}
