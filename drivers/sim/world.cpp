#include "drivers/sim/world.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <stdexcept>

#include "drivers/sim/laser.hpp"
#include "drivers/sim/people.hpp"
#include "drivers/sim/rng.hpp"
#include "drivers/sim/textures.hpp"
#include "hal/geometry.hpp"

#if ATT_SIM_HAVE_RENDER_TOF || ATT_SIM_HAVE_RENDER_COLOUR
#include "drivers/sim/render.hpp"
#endif

namespace att::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kFrontalViewRad = 55 * kDeg;
constexpr double kProfileViewRad = 120 * kDeg;

Eigen::Isometry3d planar(const Eigen::Vector3d& xyyaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(xyyaw.x(), xyyaw.y(), 0);
  t.linear() = Eigen::AngleAxisd(xyyaw.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Cylinder capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, const Material& m) {
  Cylinder c;
  c.a_m = a;
  c.b_m = b;
  c.radius_m = r;
  c.capped_spheres = true;
  c.material = m;
  return c;
}

struct Look {
  const Texture* frontal = nullptr;
  const Texture* profile_right = nullptr;  ///< seen from the person's right side
  const Texture* profile_left = nullptr;
  double frontal_w = 0.155, frontal_h = 0.205, profile_w = 0.19, profile_h = 0.21;
  Material shirt, trousers, skin, shoes, hair;
};

}  // namespace

const char* to_string(GesturePhase p) {
  switch (p) {
    case GesturePhase::kNone: return "none";
    case GesturePhase::kPreparation: return "preparation";
    case GesturePhase::kHold: return "hold";
    case GesturePhase::kRetraction: return "retraction";
  }
  return "?";
}

TofProfile tof_profile_sr4000() { return TofProfile{}; }

TofProfile tof_profile_modern() {
  TofProfile p;
  p.width = 512;
  p.height = 424;
  p.hfov_deg = 70.0;
  p.vfov_deg = 60.0;
  p.rate_hz = 30.0;
  p.unambiguous_range_m = 8.0;
  p.noise_sd_at_1m_m = 0.003;
  return p;
}

hal::Intrinsics tof_intrinsics(const TofProfile& p) {
  return hal::intrinsics_from_fov(p.width, p.height, p.hfov_deg, p.vfov_deg);
}

hal::Intrinsics colour_intrinsics(const ColourProfile& p) {
  return hal::intrinsics_from_fov(p.width, p.height, p.hfov_deg);
}

struct World::Impl {
  Scenario sc;
  hal::RobotGeometry geometry;
  SensorProfiles sensors;
  hal::Time t0{};
  RobotTrajectory robot, odom;
  std::vector<PersonModel> people;
  std::vector<Look> looks;
  std::vector<std::unique_ptr<Texture>> textures;  // owned; scene materials point here
  std::vector<const Texture*> object_textures;
  std::vector<std::string> label_textured;  ///< objects without a texture image
  /// Per person: the trouser legs' shape as the laser sees it (setup_trousers()).
  struct TrouserCut {
    double across = 0.085, deep = 0.065, flare = 0.15, hem_drop = 0.035;
    std::array<std::array<float, kTrouserHarmonics>, 2> amp{}, phase0{}, rate{}, swing{};
  };
  std::vector<TrouserCut> trouser_cuts;

  const Texture* own(Texture t) {
    textures.push_back(std::make_unique<Texture>(std::move(t)));
    return textures.back().get();
  }

  void setup_looks();
  void setup_objects();
  void setup_trousers();
  /// trousers != nullptr (the lasers): the shanks become TrouserLegs instead of capsules.
  void add_person(Scene& s, std::size_t i, const BodyPose& b, const Eigen::Vector3d* viewpoint, double t_s,
                  std::vector<TrouserLeg>* trousers) const;
  void add_objects(Scene& s, const std::vector<BodyPose>& poses) const;
  TrouserLeg trouser_leg(std::size_t i, std::size_t k, const BodyPose& b, double t_s) const;
  Scene build(double s, const Eigen::Vector3d* viewpoint, std::vector<TrouserLeg>* trousers = nullptr) const;
};

void World::Impl::setup_looks() {
  const auto& faces = face_assets();
  std::vector<const FaceAsset*> frontal;
  const FaceAsset* profile = nullptr;
  for (const auto& f : faces) {
    if (f.frontal) frontal.push_back(&f);
    else if (!profile) profile = &f;
  }
  if (frontal.empty() || !profile) throw std::runtime_error("sim face assets: need a frontal and a profile photo");
  const std::filesystem::path dir = sc.file.empty() ? std::filesystem::path(".")
                                                    : std::filesystem::path(sc.file).parent_path();
  std::set<std::pair<const FaceAsset*, bool>> used;
  for (std::size_t i = 0; i < people.size(); ++i) {
    const PersonSpec& p = sc.people[i];
    Rng rng(hash_key({sc.seed, static_cast<std::uint64_t>(NoiseStream::kPeople), i, 77}));
    Look look;
    const FaceAsset* chosen = nullptr;
    bool mirror = false;
    if (!p.face.empty()) {
      for (const auto& f : faces) {
        if (f.name == p.face) chosen = &f;
      }
      if (!chosen) {
        const std::filesystem::path path =
            std::filesystem::path(p.face).is_absolute() ? std::filesystem::path(p.face) : dir / p.face;
        look.frontal = own(load_texture(path.string(), 160));
      }
    } else {
      // Different people get different faces: cycle through the photos, then through
      // their mirror images; repeats also get a different tint.
      const std::size_t k = static_cast<std::size_t>(people[i].face_choice());
      chosen = frontal[k % frontal.size()];
      mirror = (k / frontal.size()) % 2 == 1;
    }
    if (chosen) {
      const Texture& base = mirror ? chosen->mirrored : chosen->texture;
      const bool repeat = !used.insert({chosen, mirror}).second;
      look.frontal = repeat ? own(tinted(base, 0.8 + 0.4 * rng.uniform(), Bgr{0, 4, 8})) : &base;
      look.frontal_w = chosen->face_width_m;
      look.frontal_h = chosen->face_height_m;
    }
    look.profile_right = &profile->texture;
    look.profile_left = &profile->mirrored;
    look.profile_w = profile->face_width_m;
    look.profile_h = profile->face_height_m;
    const float cr = p.clothing_reflectivity;
    look.shirt = Material{p.shirt, cr, nullptr};
    look.trousers = Material{p.trousers, std::min(1.0f, cr * 0.9f), nullptr};
    look.skin = Material{p.skin, 0.5f, nullptr};
    look.shoes = Material{Bgr{25, 25, 30}, 0.2f, nullptr};
    look.hair = Material{p.hair, 0.35f, nullptr};
    looks.push_back(look);
  }
}

void World::Impl::setup_objects() {
  const std::filesystem::path dir = sc.file.empty() ? std::filesystem::path()
                                                    : std::filesystem::path(sc.file).parent_path();
  for (const ObjectSpec& o : sc.objects) {
    std::filesystem::path tex;
    if (!o.texture.empty()) {
      tex = std::filesystem::path(o.texture).is_absolute() ? std::filesystem::path(o.texture) : dir / o.texture;
      if (!std::filesystem::exists(tex)) throw std::runtime_error(sc.file + ": object '" + o.name + "': texture " + tex.string() + " not found");
    } else {
      std::vector<std::filesystem::path> dirs;
      if (!sc.file.empty()) dirs.push_back(dir / ".." / "objects");
      dirs.insert(dirs.end(), sc.texture_dirs.begin(), sc.texture_dirs.end());
      for (const auto& d : dirs) {
        const auto cand = d / (o.name + ".png");
        if (std::filesystem::exists(cand)) {
          tex = cand;
          break;
        }
      }
    }
    if (tex.empty()) label_textured.push_back(o.name);
    object_textures.push_back(tex.empty() ? own(label_texture(o.name, o.colour)) : own(load_texture(tex.string(), 256)));
  }
}

// Trouser legs for the lasers (TrouserLeg, laser.hpp). What the real leg_tracker legs
// (positive_7, 1-3.5 m) show and a circular tube does not (docs/people.md, "The shipped
// model on simulated scans"): flatter arcs -- fitted radius / width 0.62 (circle: 0.55),
// line-fit RMS / width 0.077 (0.105), boundary length / width 1.16 (1.26) -- and a
// larger circle-fit residual, 2.6 % of the width (1.4 %). Per person and leg, seeded:
//  - an elliptic cross-section, wider across the body than deep (the fabric hangs
//    flattened between the front and back creases): semi-axes 1.05-1.3 x and
//    0.72-0.92 x the body's shank_radius (about the old tube's circumference);
//  - flare: the tube narrows towards the knee by 5-30 % (straight to boot-cut);
//  - folds (harmonics 2-5, 0.75-5 % of the radius) and small wrinkles (6-17), whose
//    phases drift with time and move with the shank's swing angle;
//  - the hem 3.5 cm below the ankle joint.
// Tried and left out (docs/people.md): i.i.d. per-beam fabric roughness (2-5 mm: the
// segments' mean angular difference and curvature overshot the real ones) and moving
// the lower legs towards the midline so that standing legs merge (the merged segment
// was a smooth flat oval; real merged pairs keep two bumps).
void World::Impl::setup_trousers() {
  for (std::size_t i = 0; i < people.size(); ++i) {
    const BodyDims& d = people[i].dims();
    Rng rng(hash_key({sc.seed, static_cast<std::uint64_t>(NoiseStream::kPeople), i, 91}));
    TrouserCut t;
    t.across = d.shank_radius * rng.uniform(1.05, 1.30);
    t.deep = d.shank_radius * rng.uniform(0.72, 0.92);
    t.flare = rng.uniform(0.05, 0.30);
    const double folds = rng.uniform(0.015, 0.05), wrinkles = rng.uniform(0.0012, 0.0036);
    for (std::size_t leg = 0; leg < 2; ++leg) {
      for (int k = 0; k < kTrouserHarmonics; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const int order = k + 2;
        const double a = order <= 5 ? folds * 2.0 / order : wrinkles * 6.0 / order;
        t.amp[leg][kk] = static_cast<float>(a * rng.uniform(0.5, 1.5));
        t.phase0[leg][kk] = static_cast<float>(rng.uniform(0.0, 2 * kPi));
        t.rate[leg][kk] = static_cast<float>(rng.uniform(-0.4, 0.4));
        t.swing[leg][kk] = static_cast<float>(rng.uniform(-1.0, 1.0) * (order <= 5 ? 2.0 : 5.0));
      }
    }
    trouser_cuts.push_back(t);
  }
}

TrouserLeg World::Impl::trouser_leg(std::size_t i, std::size_t k, const BodyPose& b, double t_s) const {
  const TrouserCut& c = trouser_cuts[i];
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d f(std::cos(b.yaw), std::sin(b.yaw), 0), l(-std::sin(b.yaw), std::cos(b.yaw), 0);
  const Eigen::Vector3d axis = b.ankle[k] - b.knee[k];
  const double len = axis.norm();
  TrouserLeg t;
  t.knee_m = b.knee[k];
  t.hem_m = b.ankle[k] + (len > 1e-9 ? Eigen::Vector3d(axis * (c.hem_drop / len)) : Eigen::Vector3d(-z * c.hem_drop));
  t.hem_m.z() = std::max(t.hem_m.z(), 0.01);
  t.lateral = l;
  t.across_m = c.across;
  t.deep_m = c.deep;
  t.flare = c.flare;
  const double swing = std::atan2(axis.dot(f), -axis.dot(z));  // shank angle in the sagittal plane
  for (int j = 0; j < kTrouserHarmonics; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    t.amp[jj] = c.amp[k][jj];
    t.phase[jj] = static_cast<float>(c.phase0[k][jj] + c.rate[k][jj] * t_s + c.swing[k][jj] * swing);
  }
  t.reflectivity = looks[i].trousers.reflectivity;
  return t;
}

void World::Impl::add_person(Scene& s, std::size_t i, const BodyPose& b, const Eigen::Vector3d* viewpoint, double t_s,
                             std::vector<TrouserLeg>* trousers) const {
  const BodyDims& d = people[i].dims();
  const Look& lk = looks[i];
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b.yaw, z).toRotationMatrix();
  for (std::size_t k = 0; k < 2; ++k) {
    s.cylinders.push_back(capsule(b.hip[k], b.knee[k], d.thigh_radius, lk.trousers));
    if (trousers) {
      trousers->push_back(trouser_leg(i, k, b, t_s));
    } else {
      s.cylinders.push_back(capsule(b.knee[k], b.ankle[k], d.shank_radius, lk.trousers));
    }
    const Eigen::Vector3d f = Rb.col(0);
    const Eigen::Vector3d heel = b.ankle[k] - 0.05 * f - z * (0.6 * d.ankle_z);
    s.cylinders.push_back(capsule(heel, b.toe[k], 0.035, lk.shoes));
    s.cylinders.push_back(capsule(b.shoulder[k], b.elbow[k], d.arm_radius, lk.shirt));
    s.cylinders.push_back(capsule(b.elbow[k], b.wrist[k], d.forearm_radius, lk.shirt));
    const Eigen::Vector3d knuckle = b.wrist[k] + 0.5 * (b.fingertip[k] - b.wrist[k]);
    s.cylinders.push_back(capsule(b.wrist[k], knuckle, 0.026, lk.skin));
    s.cylinders.push_back(capsule(knuckle, b.fingertip[k], 0.009, lk.skin));
  }
  Ellipsoid pelvis;
  pelvis.pose = Eigen::Isometry3d::Identity();
  pelvis.pose.linear() = Rb;
  pelvis.pose.translation() = b.pelvis;
  pelvis.radii_m = Eigen::Vector3d(d.pelvis_rx, d.pelvis_ry, d.pelvis_rz);
  pelvis.material = lk.trousers;
  s.ellipsoids.push_back(pelvis);
  Ellipsoid chest = pelvis;
  chest.pose.translation() = b.chest;
  chest.radii_m = Eigen::Vector3d(d.chest_rx, d.chest_ry, d.chest_rz);
  chest.material = lk.shirt;
  s.ellipsoids.push_back(chest);
  Cylinder neck;
  neck.a_m = b.neck_base - z * 0.05;
  neck.b_m = b.head - z * (0.5 * d.head_rz);
  neck.radius_m = 0.05 * d.height / 1.75;
  neck.material = lk.skin;
  s.cylinders.push_back(neck);

  Ellipsoid head;
  head.pose = Eigen::Isometry3d::Identity();
  head.pose.linear() = (Eigen::AngleAxisd(b.head_yaw, z) * Eigen::AngleAxisd(-b.head_pitch, Eigen::Vector3d::UnitY()))
                           .toRotationMatrix();
  head.pose.translation() = b.head;
  head.radii_m = Eigen::Vector3d(d.head_rx, d.head_ry, d.head_rz);
  head.material = lk.hair;
  head.skin = lk.skin.colour;
  head.face_texture = lk.frontal;
  head.face_width_m = lk.frontal_w;
  head.face_height_m = lk.frontal_h;
  if (viewpoint) {
    const Eigen::Vector3d v = head.pose.linear().transpose() * (*viewpoint - b.head);
    const double a = std::atan2(v.y(), v.x());
    if (std::abs(a) > kProfileViewRad) {
      head.face_texture = nullptr;  // back of the head: hair only
    } else if (std::abs(a) > kFrontalViewRad) {
      // Viewer on the left (+y) sees the face looking to image-left: mirrored profile.
      const double rot = a > 0 ? kPi / 2 : -kPi / 2;
      head.pose.linear() = head.pose.linear() * Eigen::AngleAxisd(rot, z).toRotationMatrix();
      head.radii_m = Eigen::Vector3d(d.head_ry, d.head_rx, d.head_rz);
      head.face_texture = a > 0 ? lk.profile_left : lk.profile_right;
      head.face_width_m = lk.profile_w;
      head.face_height_m = lk.profile_h;
    }
  }
  s.ellipsoids.push_back(head);
}

void World::Impl::add_objects(Scene& s, const std::vector<BodyPose>& poses) const {
  for (std::size_t k = 0; k < sc.objects.size(); ++k) {
    const ObjectSpec& o = sc.objects[k];
    std::optional<Eigen::Isometry3d> pose = o.rest_pose;
    for (const auto& b : poses) {
      if (b.present && b.object == static_cast<int>(k) && b.held_object_pose) pose = b.held_object_pose;
    }
    if (!pose) continue;
    const Material m{o.colour, o.reflectivity, object_textures[k]};
    if (o.shape == ObjectSpec::Shape::kBox) {
      Box bx;
      bx.pose = *pose;
      bx.half_extents_m = 0.5 * o.size_m;
      bx.material = m;
      s.boxes.push_back(bx);
    } else {
      Cylinder c;
      c.a_m = *pose * Eigen::Vector3d(0, 0, -0.5 * o.size_m.z());
      c.b_m = *pose * Eigen::Vector3d(0, 0, 0.5 * o.size_m.z());
      c.radius_m = 0.5 * o.size_m.x();
      c.material = m;
      c.texture_front = pose->linear().col(0);  // the label's centre faces the object's +x
      s.cylinders.push_back(c);
    }
  }
}

Scene World::Impl::build(double s, const Eigen::Vector3d* viewpoint, std::vector<TrouserLeg>* trousers) const {
  Scene out = sc.room;
  out.light = sc.light;
  std::vector<BodyPose> poses;
  poses.reserve(people.size());
  for (const auto& p : people) poses.push_back(p.pose(s));
  out.cylinders.reserve(out.cylinders.size() + 15 * people.size() + sc.objects.size());
  out.ellipsoids.reserve(out.ellipsoids.size() + 3 * people.size());
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (poses[i].present) add_person(out, i, poses[i], viewpoint, s, trousers);
  }
  add_objects(out, poses);
  return out;
}

World::World(Scenario scenario, hal::RobotGeometry geometry, SensorProfiles sensors) : impl_(std::make_unique<Impl>()) {
  impl_->sc = std::move(scenario);
  impl_->geometry = std::move(geometry);
  impl_->sensors = std::move(sensors);
  const Scenario& sc = impl_->sc;
  impl_->robot = RobotTrajectory(sc.robot_start, sc.robot_motion);
  // Odometry: velocities scaled by a seeded error of up to +-odometry_drift.
  Rng rng(hash_key({sc.seed, static_cast<std::uint64_t>(NoiseStream::kOdometry), 0}));
  const double lin = 1.0 + sc.odometry_drift * (rng.uniform() < 0.5 ? -1 : 1) * rng.uniform(0.5, 1.0);
  const double ang = 1.0 + sc.odometry_drift * (rng.uniform() < 0.5 ? -1 : 1) * rng.uniform(0.5, 1.0);
  impl_->odom = RobotTrajectory(Eigen::Vector3d::Zero(), sc.robot_motion, lin, ang);
  for (std::size_t i = 0; i < sc.people.size(); ++i) impl_->people.emplace_back(sc, static_cast<int>(i), impl_->robot);
  impl_->setup_looks();
  impl_->setup_objects();
  impl_->setup_trousers();
}

World::~World() = default;

const Scenario& World::scenario() const { return impl_->sc; }
std::vector<std::string> World::label_textured_objects() const { return impl_->label_textured; }
const hal::RobotGeometry& World::geometry() const { return impl_->geometry; }
const SensorProfiles& World::sensors() const { return impl_->sensors; }
hal::Time World::t0() const { return impl_->t0; }
void World::set_t0(hal::Time t0) { impl_->t0 = t0; }
double World::sim_seconds(hal::Time t) const { return hal::to_seconds(t - impl_->t0); }
hal::Time World::stamp_at(double s) const { return impl_->t0 + hal::from_seconds(s); }

Scene World::scene(hal::Time t) const { return impl_->build(sim_seconds(t), nullptr); }

Scene World::scene_for_view(hal::Time t, const Eigen::Vector3d& viewpoint_m) const {
  return impl_->build(sim_seconds(t), &viewpoint_m);
}

Eigen::Isometry3d World::base_pose(hal::Time t) const { return planar(impl_->robot.pose(sim_seconds(t))); }

hal::Odometry World::odometry(hal::Time t, std::uint64_t seq) const {
  const double s = sim_seconds(t);
  const Eigen::Vector3d p = impl_->odom.pose(s);
  const Eigen::Vector2d v = impl_->odom.velocity(s);
  hal::Odometry o;
  o.header.stamp = t;
  o.header.frame_id = "odom";
  o.header.seq = seq;
  o.x_m = p.x();
  o.y_m = p.y();
  o.yaw_rad = p.z();
  o.vx_m_s = v.x();
  o.wz_rad_s = v.y();
  return o;
}

GroundTruth World::ground_truth(hal::Time t) const {
  const double s = sim_seconds(t);
  GroundTruth g;
  g.stamp = t;
  g.world_to_base = base_pose(t);
  const Eigen::Vector2d robot_xy = g.world_to_base.translation().head<2>();
  constexpr double kDt = 0.01;
  for (std::size_t i = 0; i < impl_->people.size(); ++i) {
    const PersonModel& pm = impl_->people[i];
    const BodyPose b = pm.pose(s);
    PersonTruth pt;
    pt.id = pm.id();
    pt.name = pm.spec().name;
    pt.present = b.present;
    pt.height_m = pm.spec().height_m;
    if (b.present) {
      const BodyPose b0 = pm.pose(s - kDt), b1 = pm.pose(s + kDt);
      pt.position_m = b.root;
      if (b0.present && b1.present) pt.velocity_m_s = (b1.root - b0.root) / (2 * kDt);
      else pt.velocity_m_s.setZero();
      pt.yaw_rad = b.yaw;
      pt.head_m = b.head;
      pt.eye_m = b.eye;
      const auto a = static_cast<std::size_t>(b.gesture_arm);
      pt.shoulder_m = b.shoulder[a];
      pt.elbow_m = b.elbow[a];
      pt.hand_m = b.wrist[a] + 0.45 * (b.fingertip[a] - b.wrist[a]);
      pt.fingertip_m = b.fingertip[a];
      pt.phase = b.phase;
      if (b.target >= 0) {
        pt.pointed_target = impl_->sc.targets[static_cast<std::size_t>(b.target)].name;
        pt.pointing_direction = b.pointing_direction;
      } else {
        pt.pointing_direction.setZero();
      }
      if (b.object >= 0) {
        pt.shown_object = impl_->sc.objects[static_cast<std::size_t>(b.object)].name;
        pt.shown_object_m = b.held_object_pose ? Eigen::Vector3d(b.held_object_pose->translation())
                                               : Eigen::Vector3d(Eigen::Vector3d::Zero());
      } else {
        pt.shown_object_m.setZero();
      }
      const Eigen::Vector2d to_robot = robot_xy - b.head.head<2>();
      const double face_dir = std::atan2(to_robot.y(), to_robot.x()) - b.head_yaw;
      pt.face_towards_robot = std::cos(face_dir) > std::cos(45 * kDeg);
    } else {
      for (auto* v : {&pt.position_m, &pt.velocity_m_s, &pt.head_m, &pt.eye_m, &pt.shoulder_m, &pt.elbow_m,
                      &pt.hand_m, &pt.fingertip_m, &pt.pointing_direction, &pt.shown_object_m}) {
        v->setZero();
      }
    }
    g.persons.push_back(pt);
  }
  return g;
}

void World::render_laser(hal::Time t, int which, std::uint64_t seq, hal::LaserScan& out) const {
  const hal::Mount& mount = which == 0 ? impl_->geometry.laser_low : impl_->geometry.laser_high;
  const LaserProfile& p = which == 0 ? impl_->sensors.laser_low : impl_->sensors.laser_high;
  const Eigen::Isometry3d world_T_laser = base_pose(t) * mount.transform();
  const auto stream = which == 0 ? NoiseStream::kLaserLow : NoiseStream::kLaserHigh;
  thread_local std::vector<TrouserLeg> trousers;
  trousers.clear();
  const Scene sc = impl_->build(sim_seconds(t), nullptr, &trousers);
  render_laser_scan(sc, trousers, world_T_laser, p,
                    hash_key({impl_->sc.seed, static_cast<std::uint64_t>(stream), seq}), out);
  out.header.stamp = t;
  out.header.frame_id = which == 0 ? "laser_low" : "laser_high";
  out.header.seq = seq;
}

void World::render_tof(hal::Time t, const std::array<double, hal::kJointCount>& q, std::uint64_t seq,
                       hal::TofFrame& out) const {
  const TofProfile& p = impl_->sensors.tof;
  const Eigen::Isometry3d world_T_optical = base_pose(t) * impl_->geometry.base_to_tof_optical(q);
  out.intrinsics = tof_intrinsics(p);
#if ATT_SIM_HAVE_RENDER_TOF
  ::att::sim::render_tof(scene_for_view(t, world_T_optical.translation()), world_T_optical, p,
                         hash_key({impl_->sc.seed, static_cast<std::uint64_t>(NoiseStream::kTof), seq}), out);
#else
  // Renderer not in the tree yet: an all-invalid frame of the right size.
  const std::size_t n = static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height);
  out.depth_m.assign(n, 0.f);
  out.amplitude.assign(n, 0.f);
  out.amplitude_max = 1.f;
#endif
  out.header.stamp = t;
  out.header.frame_id = "tof_optical";
  out.header.seq = seq;
}

void World::render_colour(hal::Time t, const std::array<double, hal::kJointCount>& q, std::uint64_t seq,
                          hal::ColourImage& out) const {
  const ColourProfile& p = impl_->sensors.colour;
  const Eigen::Isometry3d world_T_optical = base_pose(t) * impl_->geometry.base_to_colour_optical(q);
  out.intrinsics = colour_intrinsics(p);
#if ATT_SIM_HAVE_RENDER_COLOUR
  ::att::sim::render_colour(scene_for_view(t, world_T_optical.translation()), world_T_optical, p,
                            hash_key({impl_->sc.seed, static_cast<std::uint64_t>(NoiseStream::kColour), seq}), out);
#else
  out.bgr.assign(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height) * 3, 0);
#endif
  out.header.stamp = t;
  out.header.frame_id = "colour_optical";
  out.header.seq = seq;
}

}  // namespace att::sim
