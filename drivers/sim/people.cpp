#include "drivers/sim/people.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "drivers/sim/rng.hpp"

namespace att::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHipSwingAmplitudeRad = 0.36;  // ~20 deg: step length ~0.3 m at 1 m/s
constexpr double kKneeFlexRad = 0.9;            // peak swing-phase knee flexion
constexpr double kGaitRampM = 0.3;              // gait amplitude fades in/out over this
constexpr double kTurnBlendS = 0.4;             // heading blend at walk corners
constexpr double kMaxHeadYawRad = 1.4;          // head relative to the body
constexpr double kMaxHeadPitchRad = 0.9;

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}
Eigen::Vector3d safe_normal(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Eigen::Vector3d(v / n) : fallback;
}
Eigen::Vector3d lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) { return a + s * (b - a); }

/// Half the distance between the ankles of a person standing at ease (m). People stand
/// with their feet apart, wider than their hip joints: in leg_tracker's annotated real
/// scans, the legs of people standing still (leg-pair midpoint moving < 0.15 m/s) are
/// 0.20-0.35 m apart (median 0.29 m), never the hip-joint width of 0.16-0.20 m that
/// vertical legs give (docs/eval/legs.md). Drawn per person from the name (0.22-0.32 m
/// between the ankles, x height / 1.75; deterministic, independent of the seed), and
/// never narrower than the hips.
double stance_half_width(const PersonSpec& p, const BodyDims& d) {
  std::uint32_t h = 2166136261u;  // FNV-1a of the name, salted so it is not the trouser cut's
  for (const char c : p.name + "/stance") h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
  const double u = static_cast<double>(h % 1001u) / 1000.0;
  return std::max(d.hip_half_width, 0.5 * (0.22 + 0.10 * u) * p.height_m / 1.75);
}

/// Two-link IK: elbow for shoulder S, wrist W, link lengths, elbow bending towards pole.
Eigen::Vector3d solve_elbow(const Eigen::Vector3d& S, Eigen::Vector3d& W, double lu, double lf,
                            const Eigen::Vector3d& pole) {
  Eigen::Vector3d d = W - S;
  double D = d.norm();
  const Eigen::Vector3d u = safe_normal(d, -Eigen::Vector3d::UnitZ());
  const double dmax = lu + lf - 1e-4, dmin = std::abs(lu - lf) + 1e-3;
  if (D > dmax || D < dmin) {
    D = std::clamp(D, dmin, dmax);
    W = S + D * u;
  }
  const double ca = std::clamp((lu * lu + D * D - lf * lf) / (2 * lu * D), -1.0, 1.0);
  const double sa = std::sqrt(1 - ca * ca);
  const Eigen::Vector3d n = safe_normal(pole - pole.dot(u) * u, u.unitOrthogonal());
  return S + lu * (ca * u + sa * n);
}

}  // namespace

// ------------------------------------------------------------- robot base ----

RobotTrajectory::RobotTrajectory(Eigen::Vector3d start, std::vector<RobotMotion> motion, double lin_scale,
                                 double ang_scale)
    : start_(std::move(start)), motion_(std::move(motion)), lin_(lin_scale), ang_(ang_scale) {}

Eigen::Vector3d RobotTrajectory::pose(double s) const {
  double x = start_.x(), y = start_.y(), th = start_.z();
  for (const RobotMotion& m : motion_) {
    if (s <= m.start_s) break;
    const double dt = std::min(s, m.start_s + m.duration_s) - m.start_s;
    const double v = m.vx_m_s * lin_, w = m.wz_rad_s * ang_;
    if (std::abs(w) < 1e-9) {
      x += v * dt * std::cos(th);
      y += v * dt * std::sin(th);
    } else {
      x += v / w * (std::sin(th + w * dt) - std::sin(th));
      y -= v / w * (std::cos(th + w * dt) - std::cos(th));
    }
    th += w * dt;
  }
  return {x, y, wrap(th)};
}

Eigen::Vector2d RobotTrajectory::velocity(double s) const {
  for (const RobotMotion& m : motion_) {
    if (s >= m.start_s && s < m.start_s + m.duration_s) return {m.vx_m_s * lin_, m.wz_rad_s * ang_};
  }
  return {0, 0};
}

// ------------------------------------------------------------------ bodies ----

BodyDims body_dims(const PersonSpec& p) {
  BodyDims d;
  const double H = p.height_m, g = p.girth_scale, k = H / 1.75;
  d.height = H;
  d.hip_z = 0.530 * H;
  d.knee_z = 0.285 * H;
  d.ankle_z = 0.039 * H;
  d.thigh = d.hip_z - d.knee_z;
  d.shank = d.knee_z - d.ankle_z;
  d.hip_half_width = 0.052 * H * std::sqrt(g);
  d.thigh_radius = std::clamp(0.075 * g * k, 0.06, 0.10);
  // The shank capsule is the trouser leg, not the bare shank: real trouser legs seen by a
  // laser at 24 cm are 0.12-0.17 m across (leg_tracker's annotated legs: median segment
  // width 0.139 m, fitted radius 0.095 m; docs/people.md). Radius 0.066-0.082 m, scaled
  // with build and (weakly) height, with a per-person "cut" of the trousers of
  // +-0.006 m drawn from the person's name (deterministic, independent of the seed).
  std::uint32_t h = 2166136261u;  // FNV-1a
  for (const char c : p.name) h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
  const double fit = (static_cast<double>(h % 1001u) / 1000.0 - 0.5) * 0.012;
  d.shank_radius = std::clamp(0.074 * g * std::sqrt(k) + fit, 0.06, 0.085);
  d.foot_length = 0.152 * H;
  // Pelvis/abdomen: sized so the 0.8 m scan plane cuts ~0.35-0.45 x 0.2-0.3 m for
  // heights 1.50-1.95 m (with the thighs); its centre sits a little below the hip joints.
  d.pelvis_rx = 0.13 * g * std::sqrt(k);
  d.pelvis_ry = 0.19 * g * std::sqrt(k);
  d.pelvis_rz = 0.15 * H;
  d.pelvis_z = d.hip_z - 0.03 * H;
  d.shoulder_z = 0.818 * H;
  d.chest_z = 0.70 * H;
  d.chest_rz = 0.16 * H;
  d.chest_rx = 0.12 * g * k;
  d.shoulder_half_width = 0.5 * p.shoulder_width_m - 0.035;
  d.chest_ry = std::max(0.5 * p.shoulder_width_m * 0.92 * std::sqrt(g), 0.12);
  d.upper_arm = 0.186 * H;
  d.forearm = 0.146 * H;
  d.hand = 0.108 * H;
  d.arm_radius = 0.045 * g * k;
  d.forearm_radius = 0.036 * g * k;
  d.head_rx = 0.100 * k;
  d.head_ry = 0.078 * k;
  d.head_rz = 0.115 * k;
  d.head_z = H - d.head_rz - 0.005;
  d.stride = 1.45 * (d.thigh + d.shank) * 0.95;
  return d;
}

PersonModel::PersonModel(const Scenario& sc, int index, const RobotTrajectory& robot)
    : spec_(sc.people.at(static_cast<std::size_t>(index))), dims_(body_dims(spec_)), index_(index) {
  for (const auto& t : sc.targets) targets_.push_back(t.position_m);
  objects_ = sc.objects;
  Rng rng(hash_key({sc.seed, static_cast<std::uint64_t>(NoiseStream::kPeople), static_cast<std::uint64_t>(index)}));
  face_choice_ = static_cast<int>((sc.seed + static_cast<std::uint64_t>(index)) % 1024);
  gait_offset_ = rng.uniform(0, 2 * kPi);
  forearm_follow_ = rng.uniform(0.2, 0.5);
  build_timeline(sc, robot);
}

void PersonModel::build_timeline(const Scenario& sc, const RobotTrajectory& robot) {
  double t = spec_.enter_time_s;
  Eigen::Vector2d p = spec_.start_m;
  double yaw = spec_.start_yaw_rad;
  const double sigma = spec_.pointing_error_deg * kPi / 180.0;
  for (std::size_t k = 0; k < spec_.script.size(); ++k) {
    const Action& a = spec_.script[k];
    // Independent draws per action, so editing one action leaves the others' draws alone.
    Rng rng(hash_key({sc.seed, static_cast<std::uint64_t>(NoiseStream::kPeople),
                      static_cast<std::uint64_t>(index_), 1000 + k}));
    const double u_prep = rng.uniform(), u_hold = rng.uniform(), u_retr = rng.uniform();
    const double e1 = rng.normal(), e2 = rng.normal(), u_dist = rng.uniform();
    Segment s;
    s.kind = a.kind;
    s.t0 = t;
    s.p0 = p;
    s.yaw0 = yaw;
    s.yaw1 = yaw;
    switch (a.kind) {
      case Action::Kind::kWalk:
      case Action::Kind::kLeave: {
        s.path.push_back(p);
        s.cum.push_back(0);
        for (const auto& w : a.waypoints) {
          if ((w - s.path.back()).norm() < 1e-6) continue;
          s.cum.push_back(s.cum.back() + (w - s.path.back()).norm());
          s.path.push_back(w);
        }
        s.speed = a.speed_m_s;
        s.t1 = t + s.cum.back() / s.speed;
        if (s.path.size() > 1) {
          const Eigen::Vector2d d = s.path.back() - s.path[s.path.size() - 2];
          s.yaw1 = std::atan2(d.y(), d.x());
        }
        p = s.path.back();
        break;
      }
      case Action::Kind::kStand:
        s.t1 = t + a.duration_s;
        break;
      case Action::Kind::kTurnToRobot: {
        const Eigen::Vector3d r = robot.pose(t);
        const Eigen::Vector2d d = r.head<2>() - p;
        s.yaw1 = d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : yaw;
        s.t1 = t + a.duration_s;
        break;
      }
      case Action::Kind::kPoint: {
        s.prep = a.preparation_s > 0 ? a.preparation_s : 0.6 + 0.6 * u_prep;
        s.hold = a.hold_s > 0 ? a.hold_s : 1.0 + 1.5 * u_hold;
        s.retr = a.retraction_s > 0 ? a.retraction_s : 0.6 + 0.6 * u_retr;
        s.t1 = t + s.prep + s.hold + s.retr;
        for (std::size_t i = 0; i < sc.targets.size(); ++i) {
          if (sc.targets[i].name == a.target) s.target = static_cast<int>(i);
        }
        s.error_rad = 0;  // direction is fixed below, once the hold-phase eye is known
        s.intended = Eigen::Vector3d(e1 * sigma, e2 * sigma, 0);  // temporarily: the two error angles
        break;
      }
      case Action::Kind::kShow: {
        const double ramp = std::min(0.7 + 0.3 * u_prep, a.duration_s / 3);
        s.prep = ramp;
        s.retr = std::min(0.7 + 0.3 * u_retr, a.duration_s / 3);
        s.hold = a.duration_s - s.prep - s.retr;
        s.t1 = t + a.duration_s;
        for (std::size_t i = 0; i < sc.objects.size(); ++i) {
          if (sc.objects[i].name == a.object) s.object = static_cast<int>(i);
        }
        s.show_distance = 0.30 + 0.15 * u_dist;
        const Eigen::Vector3d r = robot.pose(t);
        const Eigen::Vector2d d = r.head<2>() - p;
        s.towards_robot = d.norm() > 1e-6 ? Eigen::Vector2d(d / d.norm())
                                          : Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
        break;
      }
    }
    yaw = s.yaw1;
    t = s.t1;
    segs_.push_back(std::move(s));
    if (a.kind == Action::Kind::kLeave) {
      leaves_ = true;
      break;
    }
  }
  end_time_ = t;
  // Intended pointing directions: from the hold-phase eye towards the target, rotated
  // by the drawn error about two axes perpendicular to it (yaw-like and pitch-like).
  for (auto& s : segs_) {
    if (s.kind != Action::Kind::kPoint || s.target < 0) continue;
    const double ea = s.intended.x(), eb = s.intended.y();
    const BodyPose b = neutral(s, s.t0 + s.prep + 0.5 * s.hold);
    const Eigen::Vector3d T = targets_[static_cast<std::size_t>(s.target)];
    const Eigen::Vector3d u = safe_normal(T - hold_eye(b, T), Eigen::Vector3d::UnitX());
    const Eigen::Vector3d side = safe_normal(Eigen::Vector3d::UnitZ().cross(u), u.unitOrthogonal());
    const Eigen::Vector3d up = u.cross(side);
    const Eigen::Vector3d d = Eigen::AngleAxisd(eb, side) * (Eigen::AngleAxisd(ea, up) * u);
    s.intended = d.normalized();
    s.error_rad = std::acos(std::clamp(s.intended.dot(u), -1.0, 1.0));
  }
}

double PersonModel::pointing_error_rad(double s) const {
  for (const auto& seg : segs_) {
    if (seg.kind == Action::Kind::kPoint && s >= seg.t0 && s < seg.t1) return seg.error_rad;
  }
  return 0;
}

void PersonModel::head_towards(const BodyPose& b, const Eigen::Vector3d& T, double& rel_yaw, double& pitch) const {
  const Eigen::Vector3d dt = T - b.head;
  rel_yaw = std::clamp(wrap(std::atan2(dt.y(), dt.x()) - b.yaw), -kMaxHeadYawRad, kMaxHeadYawRad);
  pitch = std::clamp(std::atan2(dt.z(), dt.head<2>().norm()), -kMaxHeadPitchRad, kMaxHeadPitchRad);
}

Eigen::Vector3d PersonModel::hold_eye(const BodyPose& b, const Eigen::Vector3d& T) const {
  double rel_yaw = 0, pitch = 0;
  head_towards(b, T, rel_yaw, pitch);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(b.yaw + rel_yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY())).toRotationMatrix();
  return b.head + R * Eigen::Vector3d(0.85 * dims_.head_rx, 0, 0.01);
}

void PersonModel::arm_rest(BodyPose& b, int arm) const {
  // Arms hang slightly out and forward; while walking they swing opposite to the legs.
  const Eigen::Vector3d f(std::cos(b.yaw), std::sin(b.yaw), 0), l(-std::sin(b.yaw), std::cos(b.yaw), 0);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const double side = arm == 0 ? 1.0 : -1.0;
  const int other_leg = arm == 0 ? 1 : 0;
  const Eigen::Vector3d leg = b.knee[static_cast<std::size_t>(other_leg)] - b.hip[static_cast<std::size_t>(other_leg)];
  const double swing = 0.7 * std::atan2(leg.dot(f), -leg.dot(z));
  const auto S = b.shoulder[static_cast<std::size_t>(arm)];
  const Eigen::Vector3d du = (-z * std::cos(swing) + f * std::sin(swing) + 0.10 * side * l).normalized();
  const Eigen::Vector3d E = S + dims_.upper_arm * du;
  const double fs = swing + 0.2;
  const Eigen::Vector3d df = (-z * std::cos(fs) + f * std::sin(fs) + 0.05 * side * l).normalized();
  const Eigen::Vector3d W = E + dims_.forearm * df;
  b.elbow[static_cast<std::size_t>(arm)] = E;
  b.wrist[static_cast<std::size_t>(arm)] = W;
  b.fingertip[static_cast<std::size_t>(arm)] = W + dims_.hand * df;
}

void PersonModel::arm_point(BodyPose& b, int arm, const Eigen::Vector3d& d) const {
  // Humans put the fingertip on the eye->target line; the forearm lies between that line
  // and the shoulder->wrist line (forearm_follow_), so elbow->hand deviates from it.
  const auto a = static_cast<std::size_t>(arm);
  const Eigen::Vector3d S = b.shoulder[a], E = b.eye;
  const double lu = dims_.upper_arm, lf = dims_.forearm;
  auto elbow_for = [&](double Lw, Eigen::Vector3d& W) {
    W = E + d * Lw;
    const Eigen::Vector3d sw = safe_normal(W - S, d);
    const Eigen::Vector3d fdir = safe_normal(d + forearm_follow_ * (sw - d), d);
    return Eigen::Vector3d(W - lf * fdir);
  };
  // The most extended reachable hand on the eye-target line (people point with the arm
  // stretched out): scan the eye-wrist distance Lw downwards for the first Lw whose elbow
  // is within the upper arm's reach, then bisect between it and the step above. (The
  // elbow distance is not monotonic in Lw: for sideways or backward targets the elbow of a
  // hand just in front of the eye lies across the head, out of reach, although the arm
  // reaches far along the line. A bisection over [0.05, 1.5] assuming monotony put the
  // hand 5 cm in front of the eye for those targets.)
  constexpr double kStep = 0.02, kMinLw = 0.05, kMaxLw = 1.5;
  Eigen::Vector3d W;
  double lo = kMinLw, hi = kMinLw;
  for (double lw = kMaxLw; lw >= kMinLw; lw -= kStep)
    if ((elbow_for(lw, W) - S).norm() <= lu) {
      lo = lw;
      hi = std::min(kMaxLw, lw + kStep);
      break;
    }
  if (hi > lo)
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      if ((elbow_for(mid, W) - S).norm() <= lu) lo = mid; else hi = mid;
    }
  Eigen::Vector3d El = elbow_for(hi, W);
  b.elbow[a] = S + lu * safe_normal(El - S, d);  // exact upper-arm length
  b.wrist[a] = W;
  b.fingertip[a] = W + dims_.hand * d;
}

void PersonModel::arm_to_wrist(BodyPose& b, int arm, const Eigen::Vector3d& wrist,
                               const Eigen::Vector3d& hand_dir) const {
  const auto a = static_cast<std::size_t>(arm);
  const Eigen::Vector3d l(-std::sin(b.yaw), std::cos(b.yaw), 0);
  const double side = arm == 0 ? 1.0 : -1.0;
  Eigen::Vector3d W = wrist;
  const Eigen::Vector3d pole = -Eigen::Vector3d::UnitZ() + 0.6 * side * l;
  b.elbow[a] = solve_elbow(b.shoulder[a], W, dims_.upper_arm, dims_.forearm, pole);
  b.wrist[a] = W;
  b.fingertip[a] = W + dims_.hand * hand_dir;
}

BodyPose PersonModel::neutral(const Segment& seg, double s) const {
  BodyPose b;
  b.present = true;
  Eigen::Vector2d p = seg.p0;
  double yaw = seg.yaw0;
  double dist = 0, total = 0;
  if ((seg.kind == Action::Kind::kWalk || seg.kind == Action::Kind::kLeave) && seg.path.size() > 1) {
    total = seg.cum.back();
    dist = std::clamp((s - seg.t0) * seg.speed, 0.0, total);
    std::size_t i = 1;
    while (i + 1 < seg.cum.size() && seg.cum[i] < dist) ++i;
    const Eigen::Vector2d a = seg.path[i - 1], c = seg.path[i];
    const double seglen = seg.cum[i] - seg.cum[i - 1];
    const double u = seglen > 0 ? (dist - seg.cum[i - 1]) / seglen : 1.0;
    p = a + u * (c - a);
    const double heading = std::atan2((c - a).y(), (c - a).x());
    double prev = seg.yaw0;
    if (i >= 2) {
      const Eigen::Vector2d d0 = seg.path[i - 1] - seg.path[i - 2];
      prev = std::atan2(d0.y(), d0.x());
    }
    const double blend_m = std::min(kTurnBlendS * seg.speed, 0.5 * seglen);
    const double w = blend_m > 0 ? smoothstep((dist - seg.cum[i - 1]) / blend_m) : 1.0;
    yaw = prev + w * wrap(heading - prev);
  } else if (seg.kind == Action::Kind::kTurnToRobot) {
    const double w = seg.t1 > seg.t0 ? smoothstep((s - seg.t0) / (seg.t1 - seg.t0)) : 1.0;
    yaw = seg.yaw0 + w * wrap(seg.yaw1 - seg.yaw0);
  }
  b.yaw = wrap(yaw);
  b.head_yaw = b.yaw;
  const Eigen::Vector3d f(std::cos(b.yaw), std::sin(b.yaw), 0), l(-std::sin(b.yaw), std::cos(b.yaw), 0);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  b.root = Eigen::Vector3d(p.x(), p.y(), 0);

  // Legs: hip flexion swings sinusoidally with the distance walked; the swing leg bends
  // its knee. The pelvis drops so that the lower foot stays on the floor.
  const double ramp = total > 0 ? std::clamp(std::min(dist, total - dist) / kGaitRampM, 0.0, 1.0) : 0.0;
  const double phi = 2 * kPi * dist / dims_.stride + gait_offset_;
  // Standing, the feet are apart (stance_half_width); walking, the legs swing below the
  // hips; the stance fades with the gait ramp.
  const double splay = (1.0 - ramp) * (stance_half_width(spec_, dims_) - dims_.hip_half_width);
  double min_ankle = 1e9;
  for (int side = 0; side < 2; ++side) {
    const auto k = static_cast<std::size_t>(side);
    const double sgn = side == 0 ? 1.0 : -1.0;
    const double th = sgn * kHipSwingAmplitudeRad * ramp * std::sin(phi);
    const double c = sgn * std::cos(phi);
    const double flex = kKneeFlexRad * ramp * (c > 0 ? c * c : 0.0);
    b.hip[k] = b.root + z * dims_.hip_z + l * (sgn * dims_.hip_half_width);
    b.knee[k] = b.hip[k] + dims_.thigh * (f * std::sin(th) - z * std::cos(th));
    b.ankle[k] = b.knee[k] + dims_.shank * (f * std::sin(th - flex) - z * std::cos(th - flex));
    if (splay > 0) {
      b.knee[k] += l * (sgn * splay * dims_.thigh / (dims_.thigh + dims_.shank));
      b.ankle[k] += l * (sgn * splay);
    }
    min_ankle = std::min(min_ankle, b.ankle[k].z());
  }
  const Eigen::Vector3d drop = z * (min_ankle - dims_.ankle_z);
  for (int k = 0; k < 2; ++k) {
    b.hip[k] -= drop;
    b.knee[k] -= drop;
    b.ankle[k] -= drop;
    b.toe[k] = b.ankle[k] + f * (0.72 * dims_.foot_length) - z * (0.6 * dims_.ankle_z);
  }
  const Eigen::Vector3d base = b.root - drop;
  b.pelvis = base + z * dims_.pelvis_z;
  b.chest = base + z * dims_.chest_z;
  b.neck_base = base + z * dims_.shoulder_z;
  b.head = base + z * dims_.head_z;
  for (int k = 0; k < 2; ++k) {
    b.shoulder[k] = b.neck_base + l * ((k == 0 ? 1.0 : -1.0) * dims_.shoulder_half_width);
  }
  b.eye = b.head + f * (0.85 * dims_.head_rx) + z * 0.01;
  b.gesture_arm = spec_.right_handed ? 1 : 0;
  arm_rest(b, 0);
  arm_rest(b, 1);
  return b;
}

BodyPose PersonModel::pose(double s) const {
  if (s < spec_.enter_time_s || segs_.empty()) {
    if (segs_.empty() && s >= spec_.enter_time_s) {
      Segment st;
      st.p0 = spec_.start_m;
      st.yaw0 = st.yaw1 = spec_.start_yaw_rad;
      return neutral(st, s);
    }
    BodyPose b;
    b.present = false;
    return b;
  }
  if (s >= end_time_) {
    if (leaves_) {
      BodyPose b;
      b.present = false;
      return b;
    }
    const Segment& last = segs_.back();
    Segment st;
    st.p0 = (last.kind == Action::Kind::kWalk) ? last.path.back() : last.p0;
    st.yaw0 = st.yaw1 = last.yaw1;
    st.t0 = st.t1 = end_time_;
    return neutral(st, s);
  }
  const Segment* seg = &segs_.front();
  for (const auto& sg : segs_) {
    if (s >= sg.t0 && s < sg.t1) {
      seg = &sg;
      break;
    }
  }
  BodyPose b = neutral(*seg, s);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  if (seg->kind == Action::Kind::kPoint && seg->target >= 0) {
    const int arm = b.gesture_arm;
    const double tp = s - seg->t0;
    double w = 1.0;
    if (tp < seg->prep) {
      b.phase = GesturePhase::kPreparation;
      w = smoothstep(tp / seg->prep);
    } else if (tp < seg->prep + seg->hold) {
      b.phase = GesturePhase::kHold;
    } else {
      b.phase = GesturePhase::kRetraction;
      w = 1.0 - smoothstep((tp - seg->prep - seg->hold) / seg->retr);
    }
    b.target = seg->target;
    b.pointing_direction = seg->intended;
    // Head turns to the target (the face detector loses the face for that reason).
    const Eigen::Vector3d T = targets_[static_cast<std::size_t>(seg->target)];
    double rel_yaw = 0, pitch = 0;
    head_towards(b, T, rel_yaw, pitch);
    const Eigen::Matrix3d Rh = (Eigen::AngleAxisd(b.yaw + w * rel_yaw, z) *
                                Eigen::AngleAxisd(-w * pitch, Eigen::Vector3d::UnitY())).toRotationMatrix();
    b.head_yaw = wrap(b.yaw + w * rel_yaw);
    b.head_pitch = w * pitch;
    const Eigen::Vector3d eye_off(0.85 * dims_.head_rx, 0, 0.01);
    b.eye = hold_eye(b, T);  // the fully turned eye (hold phase) defines the arm pose
    BodyPose hold = b;
    arm_point(hold, arm, seg->intended);
    const auto a = static_cast<std::size_t>(arm);
    if (w < 1.0) {
      const Eigen::Vector3d S = b.shoulder[a];
      const Eigen::Vector3d rest_dir = safe_normal(b.fingertip[a] - b.wrist[a], -z);
      const Eigen::Vector3d el = S + dims_.upper_arm * safe_normal(lerp(b.elbow[a], hold.elbow[a], w) - S, -z);
      const Eigen::Vector3d wr = el + dims_.forearm * safe_normal(lerp(b.wrist[a], hold.wrist[a], w) - el, -z);
      const Eigen::Vector3d hd = safe_normal(lerp(rest_dir, seg->intended, w), seg->intended);
      b.elbow[a] = el;
      b.wrist[a] = wr;
      b.fingertip[a] = wr + dims_.hand * hd;
    } else {
      b.elbow[a] = hold.elbow[a];
      b.wrist[a] = hold.wrist[a];
      b.fingertip[a] = hold.fingertip[a];
    }
    b.eye = b.head + Rh * eye_off;
  } else if (seg->kind == Action::Kind::kShow && seg->object >= 0) {
    const int arm = b.gesture_arm;
    const auto a = static_cast<std::size_t>(arm);
    const double tp = s - seg->t0;
    double w = 1.0;
    if (tp < seg->prep) {
      b.phase = GesturePhase::kPreparation;
      w = smoothstep(tp / seg->prep);
    } else if (tp < seg->prep + seg->hold) {
      b.phase = GesturePhase::kHold;
    } else {
      b.phase = GesturePhase::kRetraction;
      w = 1.0 - smoothstep((tp - seg->prep - seg->hold) / seg->retr);
    }
    b.object = seg->object;
    const ObjectSpec& ob = objects_[static_cast<std::size_t>(seg->object)];
    const Eigen::Vector3d fr(seg->towards_robot.x(), seg->towards_robot.y(), 0);
    const Eigen::Vector3d lr = z.cross(fr);
    const double half_depth = 0.5 * ob.size_m.x();
    const double side = arm == 0 ? 1.0 : -1.0;
    // The person looks at the robot while showing.
    const double rel_yaw = std::clamp(wrap(std::atan2(fr.y(), fr.x()) - b.yaw), -kMaxHeadYawRad, kMaxHeadYawRad);
    b.head_yaw = wrap(b.yaw + rel_yaw);
    b.eye = b.head + Eigen::AngleAxisd(b.head_yaw, z) * Eigen::Vector3d(0.85 * dims_.head_rx, 0, 0.01);
    const Eigen::Vector3d obj_hold =
        b.root + z * (0.70 * dims_.height) + fr * seg->show_distance + lr * (0.05 * side);
    const Eigen::Vector3d grip = fr * (half_depth + 0.035) + z * 0.03;
    BodyPose hold = b;
    arm_to_wrist(hold, arm, obj_hold - grip, fr);
    const Eigen::Vector3d S = b.shoulder[a];
    const Eigen::Vector3d rest_dir = safe_normal(b.fingertip[a] - b.wrist[a], -z);
    const Eigen::Vector3d el = S + dims_.upper_arm * safe_normal(lerp(b.elbow[a], hold.elbow[a], w) - S, -z);
    const Eigen::Vector3d wr = el + dims_.forearm * safe_normal(lerp(b.wrist[a], hold.wrist[a], w) - el, -z);
    const Eigen::Vector3d hd = safe_normal(lerp(rest_dir, fr, w), fr);
    b.elbow[a] = el;
    b.wrist[a] = wr;
    b.fingertip[a] = wr + dims_.hand * hd;
    Eigen::Isometry3d op = Eigen::Isometry3d::Identity();
    op.linear() = Eigen::AngleAxisd(std::atan2(fr.y(), fr.x()), z).toRotationMatrix();
    op.translation() = wr + grip;
    b.held_object_pose = op;
  }
  return b;
}

}  // namespace att::sim
