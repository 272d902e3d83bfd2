#include "tools/bench_pointing/population.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

namespace att::pointing_eval {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr int kMatchSlackFrames = 15;  // as accuracy(): a gesture may be confirmed 0.5 s after the action

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

sim::Material material(std::mt19937_64& rng, double rmin, double rmax) {
  std::uniform_real_distribution<double> u(0, 1);
  sim::Material m;
  m.reflectivity = static_cast<float>(rmin + (rmax - rmin) * u(rng));
  m.colour = sim::Bgr{static_cast<std::uint8_t>(60 + 160 * u(rng)), static_cast<std::uint8_t>(60 + 160 * u(rng)),
                      static_cast<std::uint8_t>(60 + 160 * u(rng))};
  return m;
}

void add_box(sim::Scene& s, const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw, const sim::Material& m) {
  sim::Box b;
  b.pose = Eigen::Isometry3d::Identity();
  b.pose.translation() = centre;
  b.pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.half_extents_m = 0.5 * size;
  b.material = m;
  s.boxes.push_back(b);
}

// Distance of p from the segment a-b (floor plane).
double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d s = b - a;
  const double t = std::clamp((p - a).dot(s) / std::max(1e-9, s.squaredNorm()), 0.0, 1.0);
  return (a + t * s - p).norm();
}

std::string direction_class(double az_deg, bool right_handed) {
  const double a = std::abs(az_deg);
  if (a <= 45) return "front";
  if (a > 110) return "behind";
  // + azimuth = the person's left; the right arm's side is the right (negative).
  const bool arm_side = right_handed ? az_deg < 0 : az_deg > 0;
  return arm_side ? "arm side" : "across";
}

}  // namespace

sim::Scenario make_population_scenario(const PopulationOptions& o, int i, SessionDraw* out) {
  std::mt19937_64 rng(o.seed * 1000003ULL + static_cast<std::uint64_t>(i) * 7919ULL + 11ULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto U = [&](double a, double b) { return a + (b - a) * u(rng); };
  SessionDraw d;
  d.session = i;
  d.distance_m = U(o.distance_min_m, o.distance_max_m);
  d.off_axis_deg = U(-35, 35);
  d.facing_deg = U(-30, 30);
  d.height_m = U(1.45, 2.0);
  d.girth = U(0.7, 1.5);
  d.right_handed = u(rng) < 0.5;
  d.reflectivity = U(0.15, 0.8);
  d.shoulder_width_m = std::clamp(0.245 * d.height_m * (0.8 + 0.2 * d.girth) + U(-0.03, 0.03), 0.32, 0.56);
  const Eigen::Vector2d P = d.distance_m * Eigen::Vector2d(std::cos(d.off_axis_deg * kDeg), std::sin(d.off_axis_deg * kDeg));
  d.position_m = P;
  d.yaw_rad = std::atan2(-P.y(), -P.x()) + d.facing_deg * kDeg;

  sim::Scenario sc;
  sc.name = "population_s" + std::to_string(o.seed) + "_" + std::to_string(i);
  sc.seed = o.seed * 100000ULL + static_cast<std::uint64_t>(i) + 7;
  // Room: size 3-8 m each way, enlarged if the person would not fit 0.7 m from the walls;
  // the robot stands 0.4-1.5 m from the wall behind it.
  double W = U(3, 8), D = U(3, 8);
  const double x0 = -U(0.4, std::min(1.5, W - 2.0));
  W = std::max(W, P.x() + 0.7 - x0);
  const double x1 = x0 + W;
  double lo = std::max(-D + 0.5, P.y() + 0.7 - D), hi = std::min(-0.5, P.y() - 0.7);
  if (lo > hi) {
    D += lo - hi;
    lo = std::max(-D + 0.5, P.y() + 0.7 - D);
    hi = std::min(-0.5, P.y() - 0.7);
  }
  const double y0 = U(lo, std::max(lo, hi)), y1 = y0 + D;
  d.room_x_m = W;
  d.room_y_m = D;
  const double wall_h = U(2.4, 3.0);
  const sim::Material wall = material(rng, 0.4, 0.8);
  sim::add_wall(sc.room, {x0, y0}, {x1, y0}, wall_h, 0.1, wall);
  sim::add_wall(sc.room, {x1, y0}, {x1, y1}, wall_h, 0.1, wall);
  sim::add_wall(sc.room, {x1, y1}, {x0, y1}, wall_h, 0.1, wall);
  sim::add_wall(sc.room, {x0, y1}, {x0, y0}, wall_h, 0.1, wall);
  sc.room.floor_material = material(rng, 0.2, 0.5);
  // Furniture (2-5 pieces): shelves and cabinets against a wall, tables and sofas free;
  // not within 0.5 m of the person, not in the corridor robot -> person, not at the robot.
  const int nf = 2 + static_cast<int>(u(rng) * 4);
  for (int k = 0, tries = 0; k < nf && tries < 200; ++tries) {
    const int kind = static_cast<int>(u(rng) * 4);  // 0 shelf, 1 cabinet, 2 table, 3 sofa
    Eigen::Vector3d size;
    if (kind == 0) size = {U(0.6, 1.2), U(0.3, 0.45), U(1.2, 2.1)};
    else if (kind == 1) size = {U(0.6, 1.6), U(0.4, 0.6), U(0.7, 1.1)};
    else if (kind == 2) size = {U(0.8, 1.6), U(0.6, 1.0), U(0.7, 0.78)};
    else size = {U(1.4, 2.2), U(0.8, 0.95), U(0.75, 0.95)};
    Eigen::Vector2d c;
    double yaw = 0;
    if (kind <= 1) {  // against a wall, its back to the wall
      const int wl = static_cast<int>(u(rng) * 4);
      const double off = 0.05 + size.y() / 2;
      if (wl == 0) c = {U(x0 + 0.5, x1 - 0.5), y0 + off}, yaw = 0;
      else if (wl == 1) c = {x1 - off, U(y0 + 0.5, y1 - 0.5)}, yaw = kPi / 2;
      else if (wl == 2) c = {U(x0 + 0.5, x1 - 0.5), y1 - off}, yaw = 0;
      else c = {x0 + off, U(y0 + 0.5, y1 - 0.5)}, yaw = kPi / 2;
    } else {
      c = {U(x0 + 0.6, x1 - 0.6), U(y0 + 0.6, y1 - 0.6)};
      yaw = U(-kPi, kPi);
    }
    const double r = 0.5 * std::hypot(size.x(), size.y());
    if ((c - P).norm() < 0.5 + r || c.norm() < 0.8 + r || segment_distance(c, {0, 0}, P) < 0.5 + r) continue;
    const sim::Material m = material(rng, 0.3, 0.7);
    if (kind == 2) {  // table: top and four legs
      add_box(sc.room, {c.x(), c.y(), size.z() - 0.015}, {size.x(), size.y(), 0.03}, yaw, m);
      const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
      for (int sx : {-1, 1})
        for (int sy : {-1, 1}) {
          const Eigen::Vector2d l = c + R * Eigen::Vector2d(sx * (size.x() / 2 - 0.05), sy * (size.y() / 2 - 0.05));
          sim::Cylinder leg;
          leg.a_m = {l.x(), l.y(), 0};
          leg.b_m = {l.x(), l.y(), size.z() - 0.03};
          leg.radius_m = 0.025;
          leg.material = m;
          sc.room.cylinders.push_back(leg);
        }
    } else {
      add_box(sc.room, {c.x(), c.y(), size.z() / 2}, size, yaw, m);
    }
    ++k;
    d.furniture = k;
  }
  // Targets, one per gesture: 0-135 deg either side of the facing direction, 0.8-3.5 m
  // from the person (on the wall if the room ends first), 0-2.2 m high, >= 0.5 m apart,
  // not at the robot.
  const Eigen::Vector2d f(std::cos(d.yaw_rad), std::sin(d.yaw_rad));
  for (int k = 0; k < o.gestures_per_session; ++k) {
    for (int tries = 0; tries < 2000; ++tries) {
      const double az = U(-135, 135) * kDeg;
      const Eigen::Vector2d dir = Eigen::Rotation2Dd(az) * f;
      double rr = U(0.8, 3.5);
      // shorten to the wall (0.06 m in front of it)
      for (int ax = 0; ax < 2; ++ax) {
        const double lo_w = (ax == 0 ? x0 : y0) + 0.11, hi_w = (ax == 0 ? x1 : y1) - 0.11;
        const double p0 = P[ax], dd = dir[ax];
        if (dd > 1e-9) rr = std::min(rr, (hi_w - p0) / dd);
        if (dd < -1e-9) rr = std::min(rr, (lo_w - p0) / dd);
      }
      if (rr < 0.7) continue;
      const Eigen::Vector2d q = P + rr * dir;
      const Eigen::Vector3d t(q.x(), q.y(), U(0.0, 2.2));
      if (q.norm() < 0.8) continue;
      bool ok = true;
      for (const auto& s : sc.targets) ok = ok && (s.position_m - t).norm() >= 0.5;
      if (!ok) continue;
      char name[32];
      std::snprintf(name, sizeof name, "t%d", k);
      sc.targets.push_back({name, t});
      break;
    }
  }

  sim::PersonSpec p;
  p.name = "pop" + std::to_string(o.seed) + "_" + std::to_string(i);
  p.height_m = d.height_m;
  p.girth_scale = d.girth;
  p.shoulder_width_m = d.shoulder_width_m;
  p.right_handed = d.right_handed;
  p.clothing_reflectivity = static_cast<float>(d.reflectivity);
  // Visible colour darker with a lower NIR reflectivity (dark clothes), hue random.
  const double bright = 255 * std::clamp(d.reflectivity * U(0.8, 1.3), 0.08, 1.0);
  p.shirt = sim::Bgr{static_cast<std::uint8_t>(bright * U(0.5, 1)), static_cast<std::uint8_t>(bright * U(0.5, 1)),
                     static_cast<std::uint8_t>(bright * U(0.5, 1))};
  const double tb = U(30, 160);
  p.trousers = sim::Bgr{static_cast<std::uint8_t>(tb), static_cast<std::uint8_t>(tb * U(0.7, 1)),
                        static_cast<std::uint8_t>(tb * U(0.6, 1))};
  p.pointing_error_deg = 5.0;  // as the paper protocol (docs/eval/pointing.md)
  p.start_m = P;
  p.start_yaw_rad = d.yaw_rad;
  sim::Action st;
  st.kind = sim::Action::Kind::kStand;
  st.duration_s = 1.5;
  p.script.push_back(st);
  double dur = 1.5;
  for (const auto& t : sc.targets) {
    sim::Action pt;
    pt.kind = sim::Action::Kind::kPoint;
    pt.target = t.name;
    p.script.push_back(pt);
    st.duration_s = U(0.5, 1.1);
    p.script.push_back(st);
    dur += 5.0 + st.duration_s;  // a point action lasts at most 4.9 s
  }
  sc.people.push_back(p);
  sc.duration_s = dur + 2.0;
  if (out) *out = d;
  return sc;
}

namespace {
double head_rate(const PersonRun& r) {
  long n = 0;
  for (const auto& f : r.frames) n += f.head_valid ? 1 : 0;
  return r.frames.empty() ? 0 : static_cast<double>(n) / static_cast<double>(r.frames.size());
}
}  // namespace

std::vector<PersonRun> run_population(const PopulationOptions& o, const cp::PointingParams& params,
                                      const std::function<void(const cp::PointingPipeline&, int, int)>& debug) {
  ExperimentOptions eo;
  eo.tof = o.tof;
  eo.tof_amplitude_min = o.tof_amplitude_min;
  eo.gaze = true;
  eo.verbose = false;
  std::vector<PersonRun> runs;
  const auto t0 = std::chrono::steady_clock::now();
  const int a = o.only_session >= 0 ? o.only_session : 0, b = o.only_session >= 0 ? o.only_session + 1 : o.sessions;
  for (int i = a; i < b; ++i) {
    SessionDraw d;
    const sim::Scenario sc = make_population_scenario(o, i, &d);
    DebugFrameFn dbg;
    if (debug) dbg = [&](const cp::PointingPipeline& pp, int f, const FrameRecord&) { debug(pp, i, f); };
    runs.push_back(run_scenario(sc, eo, params, i, dbg));
    if (o.verbose) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr,
                   "population: session %d/%d: %.2f m, %+.0f deg off axis, %.2f m %s, girth %.2f, refl. %.2f: %zu frames, "
                   "%zu gestures, head in %.0f%% of the frames, face detector %ld runs, pipeline %.2f ms/frame, %.0f s elapsed\n",
                   i + 1 - a, b - a, d.distance_m, d.off_axis_deg, d.height_m, d.right_handed ? "right" : "left",
                   d.girth, d.reflectivity, runs.back().frames.size(), runs.back().gestures.size(), 100 * head_rate(runs.back()),
                   runs.back().face_detector_runs, runs.back().pipeline_ms_mean, el);
    }
  }
  return runs;
}

namespace {

struct BinDef {
  const char* dimension;
  std::vector<std::string> names;
  std::function<int(const PopulationGesture&)> of;  // bin index, -1 = none
};

std::vector<BinDef> bin_defs(const PopulationOptions& o) {
  std::vector<BinDef> b;
  BinDef dist{"distance_m", {}, nullptr};
  const int nd = static_cast<int>(std::ceil((o.distance_max_m - o.distance_min_m) / 0.5 - 1e-9));
  for (int k = 0; k < nd; ++k) {
    char s[32];
    std::snprintf(s, sizeof s, "%.1f-%.1f", o.distance_min_m + 0.5 * k, o.distance_min_m + 0.5 * (k + 1));
    dist.names.push_back(s);
  }
  const double dmin = o.distance_min_m;
  dist.of = [dmin, nd](const PopulationGesture& g) {
    return std::clamp(static_cast<int>((g.draw.distance_m - dmin) / 0.5), 0, nd - 1);
  };
  b.push_back(dist);
  b.push_back({"height_m", {"1.45-1.60", "1.60-1.75", "1.75-1.90", "1.90-2.00"}, [](const PopulationGesture& g) {
                 const double h = g.draw.height_m;
                 return h < 1.60 ? 0 : h < 1.75 ? 1 : h < 1.90 ? 2 : 3;
               }});
  b.push_back({"hand", {"right", "left"}, [](const PopulationGesture& g) { return g.draw.right_handed ? 0 : 1; }});
  b.push_back({"reflectivity", {"0.15-0.30", "0.30-0.50", "0.50-0.80"}, [](const PopulationGesture& g) {
                 const double r = g.draw.reflectivity;
                 return r < 0.30 ? 0 : r < 0.50 ? 1 : 2;
               }});
  b.push_back({"off_axis_deg", {"0-10", "10-20", "20-35"}, [](const PopulationGesture& g) {
                 const double a = std::abs(g.draw.off_axis_deg);
                 return a < 10 ? 0 : a < 20 ? 1 : 2;
               }});
  b.push_back({"girth", {"0.70-0.95", "0.95-1.20", "1.20-1.50"}, [](const PopulationGesture& g) {
                 const double a = g.draw.girth;
                 return a < 0.95 ? 0 : a < 1.20 ? 1 : 2;
               }});
  b.push_back({"target", {"front", "arm side", "across", "behind"}, [](const PopulationGesture& g) {
                 return g.direction == "front" ? 0 : g.direction == "arm side" ? 1 : g.direction == "across" ? 2 : 3;
               }});
  b.push_back({"target_height_m", {"0.0-0.7", "0.7-1.5", "1.5-2.2"}, [](const PopulationGesture& g) {
                 return g.target_height_m < 0.7 ? 0 : g.target_height_m < 1.5 ? 1 : 2;
               }});
  return b;
}

void finish_bin(PopulationBin& b, const std::vector<const PopulationGesture*>& gs) {
  b.actions = static_cast<int>(gs.size());
  double ms = 0;
  for (const auto* g : gs) {
    ms += g->pipeline_ms;
    if (!g->detected) {
      const std::string c = miss_cause(*g);
      for (std::size_t k = 0; k < std::size(kMissCauses); ++k)
        if (c == kMissCauses[k]) ++b.misses[k];
      continue;
    }
    ++b.gestures;
    b.targets_ok += g->target_ok ? 1 : 0;
    b.over15 += g->eh_perception_deg > 15 ? 1 : 0;
    b.e_d_mean_m += g->eh_e_d_m;
    b.e_theta_mean_deg += g->eh_e_theta_deg;
    b.el_e_d_mean_m += g->el_e_d_m;
    b.el_e_theta_mean_deg += g->el_e_theta_deg;
    b.perception_eh_mean_deg += g->eh_perception_deg;
    b.perception_el_mean_deg += g->el_perception_deg;
    b.perception_eh_max_deg = std::max(b.perception_eh_max_deg, g->eh_perception_deg);
  }
  b.ms_mean = gs.empty() ? 0 : ms / static_cast<double>(gs.size());
  if (b.gestures > 0) {
    const double n = b.gestures;
    b.e_d_mean_m /= n;
    b.e_theta_mean_deg /= n;
    b.el_e_d_mean_m /= n;
    b.el_e_theta_mean_deg /= n;
    b.perception_eh_mean_deg /= n;
    b.perception_el_mean_deg /= n;
  }
}

}  // namespace

const char* miss_cause(const PopulationGesture& g) {
  if (g.detected) return "";
  if (g.hold_head_rate < 0.5) return kMissCauses[0];
  if (g.hold_arm_rate < 0.5) return kMissCauses[1];
  if (g.hold_cut_rate > 0.5) return kMissCauses[2];
  if (g.hold_posterior_max < 0.5) return kMissCauses[3];
  return kMissCauses[4];
}

PopulationResult population_accuracy(const PopulationOptions& o, const std::vector<PersonRun>& runs,
                                     const cp::PointingParams& params, const cp::PhaseHmm& model) {
  PopulationResult res;
  for (const auto& run : runs) {
    SessionDraw d;
    (void)make_population_scenario(o, run.person, &d);
    const std::string expect = "pop" + std::to_string(o.seed) + "_" + std::to_string(run.person);
    if (run.name != expect)
      throw std::invalid_argument("run '" + run.name + "' is not session " + std::to_string(run.person) + " of seed " +
                                  std::to_string(o.seed) + " (expected '" + expect + "')");
    std::vector<double> post(run.frames.size(), 0.0);
    std::vector<Detection> dets;
    {
      cp::GestureDetector det(params.phase, params.target, model);
      for (std::size_t k = 0; k < run.frames.size(); ++k) {
        if (auto gg = det.update(run.frames[k].obs, run.targets)) dets.push_back({static_cast<int>(k), *gg});
        post[k] = det.posterior()[static_cast<std::size_t>(cp::Phase::kHold)];
      }
    }
    for (std::size_t gi = 0; gi < run.gestures.size(); ++gi) {
      const TruthGesture& tg = run.gestures[gi];
      if (tg.target < 0) continue;
      PopulationGesture g;
      g.session = run.person;
      g.index = static_cast<int>(gi);
      g.draw = d;
      g.pipeline_ms = run.pipeline_ms_mean;
      const cp::Target& T = run.targets[static_cast<std::size_t>(tg.target)];
      const Eigen::Vector2d to_t = T.position_m.head<2>() - d.position_m;
      const Eigen::Vector2d f(std::cos(d.yaw_rad), std::sin(d.yaw_rad));
      g.target_azimuth_deg = std::atan2(f.x() * to_t.y() - f.y() * to_t.x(), f.dot(to_t)) / kDeg;
      g.target_height_m = T.position_m.z();
      g.direction = direction_class(g.target_azimuth_deg, d.right_handed);
      int arm = 0, cut = 0, head = 0, nh = 0;
      for (int k = tg.hold_begin; k < tg.hold_end; ++k) {
        const FrameRecord& fr = run.frames[static_cast<std::size_t>(k)];
        ++nh;
        head += fr.head_valid ? 1 : 0;
        g.hold_posterior_max = std::max(g.hold_posterior_max, post[static_cast<std::size_t>(k)]);
        if (!fr.obs.features.valid) continue;
        ++arm;
        g.hold_r_m += fr.obs.features.r_m;
        g.hold_phi_deg += fr.obs.features.phi_rad / kDeg;
        g.hold_v_m_s += fr.obs.features.v_m_s;
        cut += fr.obs.hand_cut ? 1 : 0;
        g.hold_hand_err_m += (fr.obs.hand_m - fr.hand).norm();
      }
      g.hold_arm_rate = nh ? static_cast<double>(arm) / nh : 0;
      g.hold_head_rate = nh ? static_cast<double>(head) / nh : 0;
      g.hold_cut_rate = arm ? static_cast<double>(cut) / arm : 0;
      g.hold_hand_err_m = arm ? g.hold_hand_err_m / arm : 0;
      if (arm) {
        g.hold_r_m /= arm;
        g.hold_phi_deg /= arm;
        g.hold_v_m_s /= arm;
      }
      const Detection* det = nullptr;
      for (const auto& x : dets)
        if (x.frame >= tg.begin && x.frame < tg.end + kMatchSlackFrames) {
          det = &x;
          break;
        }
      if (det) {
        g.detected = true;
        const FrameRecord& fr = run.frames[static_cast<std::size_t>(det->frame)];
        double dd = 0, aa = 0;
        cp::ray_point_error(det->g.eye_hand, T.position_m, dd, aa);
        g.eh_e_d_m = dd;
        g.eh_e_theta_deg = aa / kDeg;
        cp::ray_point_error(det->g.elbow_hand, T.position_m, dd, aa);
        g.el_e_d_m = dd;
        g.el_e_theta_deg = aa / kDeg;
        g.target_ok = det->g.eye_hand_target.name == T.name;
        g.eh_perception_deg = angle_deg(det->g.eye_hand.direction, fr.hand - fr.eye);
        g.el_perception_deg = angle_deg(det->g.elbow_hand.direction, fr.hand - fr.elbow);
        g.target_distance_m = (T.position_m - fr.eye).norm();
      }
      res.gestures.push_back(g);
    }
  }
  std::vector<const PopulationGesture*> all;
  for (const auto& g : res.gestures) all.push_back(&g);
  res.overall.dimension = "all";
  res.overall.name = "all";
  finish_bin(res.overall, all);
  for (const BinDef& bd : bin_defs(o)) {
    for (std::size_t k = 0; k < bd.names.size(); ++k) {
      std::vector<const PopulationGesture*> gs;
      for (const auto& g : res.gestures)
        if (bd.of(g) == static_cast<int>(k)) gs.push_back(&g);
      PopulationBin b;
      b.dimension = bd.dimension;
      b.name = bd.names[k];
      finish_bin(b, gs);
      res.bins.push_back(b);
    }
  }
  return res;
}

bool write_population_plot(const PopulationResult& r, const std::string& path, const std::string& title) {
  const int W = 1380, H = 470, pw = 380, ph = 330, top = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double xmin = 1.0, xmax = 4.5;
  struct Panel {
    const char* ylabel;
    double ymax;
  };
  const Panel panels[3] = {{"point actions with a gesture [%]", 100}, {"e_theta to the target [deg]", 40},
                           {"perception error [deg]", 30}};
  const cv::Scalar blue(200, 80, 0), red(0, 0, 200), green(0, 150, 0);
  for (int pi = 0; pi < 3; ++pi) {
    const int x0 = 70 + pi * (pw + 75), y0 = top + ph;
    auto px = [&](double x, double y) {
      return cv::Point(x0 + static_cast<int>((x - xmin) / (xmax - xmin) * pw),
                       y0 - static_cast<int>(std::clamp(y, 0.0, panels[pi].ymax) / panels[pi].ymax * ph));
    };
    cv::rectangle(img, cv::Point(x0, top), cv::Point(x0 + pw, y0), cv::Scalar(0, 0, 0), 1);
    for (int k = 0; k <= 7; ++k) {
      const double x = xmin + k * 0.5;
      char b[32];
      std::snprintf(b, sizeof b, "%.1f", x);
      cv::putText(img, b, px(x, 0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
    }
    for (int k = 0; k <= 5; ++k) {
      const double y = k * panels[pi].ymax / 5;
      char b[32];
      std::snprintf(b, sizeof b, "%.0f", y);
      cv::putText(img, b, px(xmin, y) + cv::Point(-34, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
      cv::line(img, px(xmin, y), px(xmax, y), cv::Scalar(230, 230, 230), 1);
    }
    cv::putText(img, "person distance from the robot [m]", cv::Point(x0 + 60, y0 + 40), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
    cv::putText(img, panels[pi].ylabel, cv::Point(x0, top - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
    // series: value of a gesture (NaN = not in this series)
    struct Series {
      cv::Scalar col;
      std::function<double(const PopulationGesture&)> v;
      const char* label;
    };
    std::vector<Series> ss;
    if (pi == 0) {
      ss.push_back({green, [](const PopulationGesture& g) { return g.detected ? 100.0 : 0.0; }, "gesture"});
      ss.push_back({blue, [](const PopulationGesture& g) { return g.detected && g.target_ok ? 100.0 : 0.0; },
                    "gesture with the right target"});
    } else if (pi == 1) {
      ss.push_back({blue, [](const PopulationGesture& g) { return g.detected ? g.eh_e_theta_deg : NAN; }, "eye-hand"});
      ss.push_back({red, [](const PopulationGesture& g) { return g.detected ? g.el_e_theta_deg : NAN; }, "elbow-hand"});
    } else {
      ss.push_back({blue, [](const PopulationGesture& g) { return g.detected ? g.eh_perception_deg : NAN; }, "eye-hand"});
      ss.push_back({red, [](const PopulationGesture& g) { return g.detected ? g.el_perception_deg : NAN; }, "elbow-hand"});
    }
    for (std::size_t si = 0; si < ss.size(); ++si) {
      const Series& s = ss[si];
      if (pi > 0) {
        const cv::Scalar c(255 - (255 - s.col[0]) * 0.35, 255 - (255 - s.col[1]) * 0.35, 255 - (255 - s.col[2]) * 0.35);
        for (const auto& g : r.gestures) {
          const double v = s.v(g);
          if (!std::isnan(v)) cv::circle(img, px(g.draw.distance_m, v) + cv::Point(static_cast<int>(si) * 3, 0), 2, c, -1);
        }
      }
      cv::Point prev(-1, -1);
      for (int b = 0; b < 7; ++b) {
        double sum = 0, s2 = 0;
        int n = 0;
        for (const auto& g : r.gestures) {
          const double v = s.v(g);
          if (std::isnan(v) || g.draw.distance_m < xmin + 0.5 * b || g.draw.distance_m >= xmin + 0.5 * (b + 1)) continue;
          sum += v;
          s2 += v * v;
          ++n;
        }
        if (n < 3) continue;
        const double m = sum / n, sd = std::sqrt(std::max(0.0, s2 / n - m * m));
        const double xc = xmin + 0.5 * b + 0.25 + (si ? 0.03 : -0.03);
        const cv::Point p = px(xc, m);
        if (pi > 0) cv::line(img, px(xc, std::max(0.0, m - sd)), px(xc, m + sd), s.col, 1);
        cv::circle(img, p, 4, s.col, -1);
        if (prev.x >= 0) cv::line(img, prev, p, s.col, 2);
        prev = p;
      }
      cv::putText(img, s.label, cv::Point(x0 + 10, top + 20 + 18 * static_cast<int>(si)), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  s.col, 1);
    }
  }
  cv::putText(img, title, cv::Point(20, 24), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  try {
    return cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace att::pointing_eval
