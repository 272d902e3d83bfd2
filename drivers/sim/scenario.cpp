// Scenario YAML -> Scenario. The format is documented in docs/sim.md; every key is
// declared through config::Reader, so unknown keys and bad values are errors naming
// file:line:key.
#include <cmath>
#include <filesystem>
#include <array>
#include <set>

#include "config/src/reader.hpp"
#include "drivers/sim/world.hpp"

namespace att::sim {
namespace {

using config::Reader;

constexpr double kPi = 3.14159265358979323846;

/// Colours are written [red, green, blue] in YAML (and in def_rgb); stored as Bgr.
Bgr read_rgb(Reader& r, const std::string& key, std::array<int, 3> def_rgb, const std::string& what) {
  const auto v = r.get_doubles(key, {double(def_rgb[0]), double(def_rgb[1]), double(def_rgb[2])}, 3, "0..255",
                               what + " colour as [red, green, blue]");
  for (double c : v) {
    if (c < 0 || c > 255) r.fail(key, "colour components must be in [0, 255]");
  }
  Bgr out;
  out.r = static_cast<std::uint8_t>(std::lround(v[0]));
  out.g = static_cast<std::uint8_t>(std::lround(v[1]));
  out.b = static_cast<std::uint8_t>(std::lround(v[2]));
  return out;
}

Material read_material(Reader& r, std::array<int, 3> def_rgb, float def_refl, const std::string& what) {
  Material m;
  m.colour = read_rgb(r, "colour_rgb", def_rgb, what);
  m.reflectivity = static_cast<float>(
      r.get_double("reflectivity", def_refl, 0.0, 1.0, "", what + " near-infrared reflectivity"));
  return m;
}

Eigen::Vector3d vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }
Eigen::Vector2d vec2(const std::vector<double>& v) { return {v[0], v[1]}; }

/// A list of [x, y] points (walk waypoints).
std::vector<Eigen::Vector2d> read_points(Reader& r, const std::string& key, const std::string& description) {
  YAML::Node n = r.raw(key, "list", description);
  std::vector<Eigen::Vector2d> out;
  if (!n || n.IsNull()) return out;
  if (!n.IsSequence()) r.fail(key, "expected a list of [x, y] points");
  for (const auto& p : n) {
    if (!p.IsSequence() || p.size() != 2) r.fail(key, "expected a list of [x, y] points");
    double x = 0, y = 0;
    if (!YAML::convert<double>::decode(p[0], x) || !YAML::convert<double>::decode(p[1], y) ||
        !std::isfinite(x) || !std::isfinite(y)) {
      r.fail(key, "expected numbers in [x, y] points");
    }
    out.emplace_back(x, y);
  }
  return out;
}

/// Iterates a list of maps, giving a Reader per element named "key[i]".
template <class F>
void for_each_map(Reader& r, const std::string& key, const std::string& description, F&& f) {
  YAML::Node n = r.raw(key, "list", description);
  if (!n || n.IsNull()) return;
  if (!n.IsSequence()) r.fail(key, "expected a list");
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap()) {
      throw config::ConfigError(config::where(r.file(), n[i]) + ": key '" + r.path(key) + "[" +
                                std::to_string(i) + "]': expected a map");
    }
    Reader e(n[i], r.file(), r.path(key) + "[" + std::to_string(i) + "]", r.log());
    f(e, i);
    e.finish();
  }
}

Eigen::Isometry3d planar_pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

void add_box(Scene& s, const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, const Material& m) {
  Box b;
  b.pose = pose;
  b.half_extents_m = 0.5 * size;
  b.material = m;
  s.boxes.push_back(b);
}

void add_leg(Scene& s, const Eigen::Vector3d& xy0, double top_z, double radius, const Material& m) {
  Cylinder c;
  c.a_m = Eigen::Vector3d(xy0.x(), xy0.y(), 0.0);
  c.b_m = Eigen::Vector3d(xy0.x(), xy0.y(), top_z);
  c.radius_m = radius;
  c.material = m;
  s.cylinders.push_back(c);
}

void read_room(Reader& room, Scene& s) {
  {
    Reader f = room.child("floor", "the floor plane z = 0");
    s.has_floor = f.get_bool("enabled", true, "render an infinite floor at z = 0");
    s.floor_material = read_material(f, {130, 110, 90}, 0.3f, "floor");
    f.finish();
  }
  for_each_map(room, "walls", "walls as vertical slabs between two floor points", [&](Reader& w, std::size_t) {
    const Eigen::Vector2d a = vec2(w.get_doubles("from_m", {0, 0}, 2, "m", "start point on the floor (world)"));
    const Eigen::Vector2d b = vec2(w.get_doubles("to_m", {1, 0}, 2, "m", "end point on the floor (world)"));
    const double h = w.get_double("height_m", 2.5, 0.05, 10, "m", "wall height");
    const double th = w.get_double("thickness_m", 0.1, 0.01, 2, "m", "wall thickness (centred on the line)");
    const Material m = read_material(w, {200, 200, 190}, 0.7f, "wall");
    if ((b - a).norm() < 1e-3) w.fail("to_m", "wall has zero length");
    add_wall(s, a, b, h, th, m);
  });
  for_each_map(room, "boxes", "furniture and other boxes", [&](Reader& b, std::size_t) {
    b.get_string("name", "", "label for humans (not used by the simulator)");
    const auto c = b.get_doubles("centre_m", {0, 0, 0.5}, 3, "m", "box centre (world)");
    const auto sz = b.get_doubles("size_m", {1, 1, 1}, 3, "m", "box size along its x, y, z");
    for (double v : sz) {
      if (v <= 0) b.fail("size_m", "sizes must be positive");
    }
    const double yaw = b.get_double("yaw_rad", 0, -2 * kPi, 2 * kPi, "rad", "rotation about z");
    add_box(s, planar_pose(c[0], c[1], c[2], yaw), vec3(sz), read_material(b, {150, 120, 90}, 0.5f, "box"));
  });
  for_each_map(room, "cylinders", "vertical or slanted cylinders (poles, legs)", [&](Reader& b, std::size_t) {
    b.get_string("name", "", "label for humans (not used by the simulator)");
    Cylinder cy;
    cy.a_m = vec3(b.get_doubles("a_m", {0, 0, 0}, 3, "m", "axis start point (world)"));
    cy.b_m = vec3(b.get_doubles("b_m", {0, 0, 1}, 3, "m", "axis end point (world)"));
    cy.radius_m = b.get_double("radius_m", 0.03, 0.001, 5, "m", "radius");
    cy.material = read_material(b, {90, 90, 90}, 0.5f, "cylinder");
    if ((cy.b_m - cy.a_m).norm() < 1e-4) b.fail("b_m", "cylinder has zero length");
    s.cylinders.push_back(cy);
  });
  for_each_map(room, "tables", "tables: a top and four cylindrical legs", [&](Reader& t, std::size_t) {
    t.get_string("name", "", "label for humans (not used by the simulator)");
    const auto c = t.get_doubles("centre_m", {0, 0}, 2, "m", "table centre on the floor (world)");
    const auto sz = t.get_doubles("size_m", {1.2, 0.8}, 2, "m", "top length (x) and width (y)");
    const double h = t.get_double("height_m", 0.75, 0.2, 1.5, "m", "height of the top surface");
    const double th = t.get_double("top_thickness_m", 0.03, 0.005, 0.2, "m", "top thickness");
    const double yaw = t.get_double("yaw_rad", 0, -2 * kPi, 2 * kPi, "rad", "rotation about z");
    const double lr = t.get_double("leg_radius_m", 0.025, 0.005, 0.2, "m", "leg radius");
    const Material m = read_material(t, {120, 90, 60}, 0.5f, "table");
    const Eigen::Isometry3d pose = planar_pose(c[0], c[1], h - th / 2, yaw);
    add_box(s, pose, {sz[0], sz[1], th}, m);
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        const Eigen::Vector3d p = planar_pose(c[0], c[1], 0, yaw) *
                                  Eigen::Vector3d(sx * (sz[0] / 2 - 2 * lr), sy * (sz[1] / 2 - 2 * lr), 0);
        add_leg(s, p, h - th, lr, m);
      }
    }
  });
  for_each_map(room, "chairs", "chairs: seat, four legs and a back rest", [&](Reader& t, std::size_t) {
    t.get_string("name", "", "label for humans (not used by the simulator)");
    const auto c = t.get_doubles("centre_m", {0, 0}, 2, "m", "seat centre on the floor (world)");
    const double yaw = t.get_double("yaw_rad", 0, -2 * kPi, 2 * kPi, "rad", "direction the seat faces");
    const double w = t.get_double("seat_size_m", 0.45, 0.2, 1.0, "m", "seat width and depth");
    const double h = t.get_double("seat_height_m", 0.45, 0.2, 1.0, "m", "seat height");
    const double bh = t.get_double("back_height_m", 0.9, 0.0, 1.5, "m", "top of the back rest (0 = stool)");
    const double lr = t.get_double("leg_radius_m", 0.015, 0.005, 0.1, "m", "leg radius");
    const Material m = read_material(t, {80, 60, 50}, 0.5f, "chair");
    const Eigen::Isometry3d base = planar_pose(c[0], c[1], 0, yaw);
    add_box(s, base * planar_pose(0, 0, h - 0.02, 0), {w, w, 0.04}, m);
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        add_leg(s, base * Eigen::Vector3d(sx * (w / 2 - lr), sy * (w / 2 - lr), 0), h - 0.04, lr, m);
      }
    }
    if (bh > h + 0.05) {
      add_box(s, base * planar_pose(-w / 2 + 0.015, 0, (h + bh) / 2, 0), {0.03, w, bh - h}, m);
    }
  });
  for_each_map(room, "shelves", "open shelves: side panels, boards and a back panel", [&](Reader& t, std::size_t) {
    t.get_string("name", "", "label for humans (not used by the simulator)");
    const auto c = t.get_doubles("centre_m", {0, 0}, 2, "m", "shelf centre on the floor (world)");
    const auto sz = t.get_doubles("size_m", {0.8, 0.35, 1.8}, 3, "m", "width (x), depth (y), height (z)");
    const double yaw = t.get_double("yaw_rad", 0, -2 * kPi, 2 * kPi, "rad", "rotation about z; open side is -y");
    const int levels = t.get_int("levels", 4, 1, 20, "", "number of boards");
    const Material m = read_material(t, {170, 150, 120}, 0.55f, "shelf");
    const Eigen::Isometry3d base = planar_pose(c[0], c[1], 0, yaw);
    const double pt = 0.02;
    for (int sx : {-1, 1}) {
      add_box(s, base * planar_pose(sx * (sz[0] / 2 - pt / 2), 0, sz[2] / 2, 0), {pt, sz[1], sz[2]}, m);
    }
    add_box(s, base * planar_pose(0, sz[1] / 2 - pt / 2, sz[2] / 2, 0), {sz[0], pt, sz[2]}, m);
    for (int k = 0; k < levels; ++k) {
      const double z = levels == 1 ? sz[2] - pt / 2 : pt / 2 + k * (sz[2] - pt) / (levels - 1);
      add_box(s, base * planar_pose(0, 0, z, 0), {sz[0], sz[1], pt}, m);
    }
  });
}

Action read_action(Reader& e, const std::set<std::string>& targets, const std::set<std::string>& objects) {
  static const char* kKinds[] = {"walk", "stand", "turn_to_robot", "point", "show", "leave"};
  std::string kind;
  for (const char* k : kKinds) {
    if (e.has(k)) {
      if (!kind.empty()) e.fail(k, "one action per script entry ('" + kind + "' and '" + k + "')");
      kind = k;
    }
  }
  if (kind.empty()) e.fail("", "script entry must be one of walk, stand, turn_to_robot, point, show, leave");
  Reader a = e.child(kind, "action parameters");
  Action act;
  if (kind == "walk" || kind == "leave") {
    act.kind = kind == "walk" ? Action::Kind::kWalk : Action::Kind::kLeave;
    act.waypoints = read_points(a, "to_m", "waypoints [[x, y], ...] on the floor (world)");
    if (act.waypoints.empty()) a.fail("to_m", "needs at least one waypoint");
    act.speed_m_s = a.get_double("speed_m_s", 1.0, 0.1, 3.0, "m/s", "walking speed");
    act.duration_s = 0;
  } else if (kind == "stand") {
    act.kind = Action::Kind::kStand;
    act.duration_s = a.get_double("duration_s", 1.0, 0.0, 3600, "s", "how long to stand still");
  } else if (kind == "turn_to_robot") {
    act.kind = Action::Kind::kTurnToRobot;
    act.duration_s = a.get_double("duration_s", 1.0, 0.05, 60, "s", "time to turn the body to face the robot");
  } else if (kind == "point") {
    act.kind = Action::Kind::kPoint;
    act.target = a.get_string("target", "", "name of a target in 'targets'");
    if (!targets.count(act.target)) a.fail("target", "unknown target '" + act.target + "'");
    act.preparation_s = a.get_double("preparation_s", 0, 0, 10, "s", "arm rises (0 = drawn per person)");
    act.hold_s = a.get_double("hold_s", 0, 0, 60, "s", "arm held still (0 = drawn per person)");
    act.retraction_s = a.get_double("retraction_s", 0, 0, 10, "s", "arm returns (0 = drawn per person)");
    act.duration_s = 0;
  } else {
    act.kind = Action::Kind::kShow;
    act.object = a.get_string("object", "", "name of an object in 'objects'");
    if (!objects.count(act.object)) a.fail("object", "unknown object '" + act.object + "'");
    act.duration_s = a.get_double("duration_s", 4.0, 1.0, 600, "s", "total, including raising and lowering");
  }
  a.finish();
  return act;
}

}  // namespace

Scenario load_scenario(const std::string& path) {
  YAML::Node root = config::load_yaml_file(path);
  Reader r(root, path);
  Scenario sc;
  sc.file = path;
  sc.name = r.get_string("name", std::filesystem::path(path).stem().string(), "scenario name");
  sc.seed = static_cast<std::uint64_t>(r.get_int("seed", 1, 0, 2147483647, "", "noise and per-person draws"));
  sc.duration_s = r.get_double("duration_s", 30.0, 0.1, 86400, "s", "default length of a run");
  {
    Reader l = r.child("light", "lighting for the colour camera");
    const auto d = l.get_doubles("direction", {-0.3, 0.2, -1.0}, 3, "", "direction the light travels (world)");
    sc.light.direction = vec3(d);
    if (sc.light.direction.norm() < 1e-6) l.fail("direction", "must not be zero");
    sc.light.ambient = l.get_double("ambient", 0.45, 0, 1, "", "ambient light share");
    sc.light.diffuse = l.get_double("diffuse", 0.55, 0, 1, "", "directional light share");
    l.finish();
  }
  {
    Reader room = r.child("room", "static geometry");
    read_room(room, sc.room);
    room.finish();
  }
  sc.room.light = sc.light;
  std::set<std::string> target_names, object_names;
  for_each_map(r, "targets", "named pointing targets", [&](Reader& t, std::size_t) {
    TargetSpec ts;
    ts.name = t.get_string("name", "", "unique name");
    if (ts.name.empty()) t.fail("name", "targets need a name");
    if (!target_names.insert(ts.name).second) t.fail("name", "duplicate target '" + ts.name + "'");
    ts.position_m = vec3(t.get_doubles("position_m", {0, 0, 0}, 3, "m", "target point (world)"));
    sc.targets.push_back(ts);
  });
  for_each_map(r, "objects", "objects that people show", [&](Reader& o, std::size_t) {
    ObjectSpec os;
    os.name = o.get_string("name", "", "unique name; config/objects/<name>.png is its texture if present");
    if (os.name.empty()) o.fail("name", "objects need a name");
    if (!object_names.insert(os.name).second) o.fail("name", "duplicate object '" + os.name + "'");
    os.shape = o.get_string("shape", "box", "geometry", {"box", "cylinder"}) == "box" ? ObjectSpec::Shape::kBox
                                                                                       : ObjectSpec::Shape::kCylinder;
    os.size_m = vec3(o.get_doubles("size_m", {0.08, 0.08, 0.2}, 3, "m", "box x,y,z; cylinder diameter, diameter, height"));
    for (int k = 0; k < 3; ++k) {
      if (os.size_m[k] <= 0 || os.size_m[k] > 2) o.fail("size_m", "sizes must be in (0, 2] m");
    }
    os.texture = o.get_string("texture", "", "image file relative to the scenario ('' = config/objects/<name>.png or a label)");
    const Material m = read_material(o, {200, 60, 40}, 0.6f, "object");
    os.colour = m.colour;
    os.reflectivity = m.reflectivity;
    if (o.has("rest_m")) {
      const auto p = o.get_doubles("rest_m", {0, 0, 0}, 3, "m", "where its centre rests when nobody holds it (world)");
      const double yaw = o.get_double("rest_yaw_rad", 0, -2 * kPi, 2 * kPi, "rad", "rotation about z at rest");
      os.rest_pose = planar_pose(p[0], p[1], p[2], yaw);
    } else {
      o.get_double("rest_yaw_rad", 0, -2 * kPi, 2 * kPi, "rad", "rotation about z at rest");
    }
    sc.objects.push_back(os);
  });
  {
    Reader rb = r.child("robot", "the robot base");
    const auto p = rb.get_doubles("start_m", {0, 0}, 2, "m", "start position (world)");
    const double yaw = rb.get_double("start_yaw_rad", 0, -2 * kPi, 2 * kPi, "rad", "start heading (world)");
    sc.robot_start = Eigen::Vector3d(p[0], p[1], yaw);
    sc.odometry_drift = rb.get_double("odometry_drift", 0.0, 0.0, 0.5, "",
                                      "odometry scale error, fraction of travelled distance / turned angle");
    for_each_map(rb, "motion", "piecewise-constant base velocity commands", [&](Reader& m, std::size_t) {
      RobotMotion mo;
      mo.start_s = m.get_double("start_s", 0, 0, 86400, "s", "start time");
      mo.duration_s = m.get_double("duration_s", 1, 0, 86400, "s", "duration");
      mo.vx_m_s = m.get_double("vx_m_s", 0, -2, 2, "m/s", "forward speed (base frame)");
      mo.wz_rad_s = m.get_double("wz_rad_s", 0, -3, 3, "rad/s", "turn rate");
      if (!sc.robot_motion.empty()) {
        const RobotMotion& prev = sc.robot_motion.back();
        if (mo.start_s < prev.start_s + prev.duration_s - 1e-9) {
          m.fail("start_s", "motion segments must be in time order and must not overlap");
        }
      }
      sc.robot_motion.push_back(mo);
    });
    rb.finish();
  }
  std::set<std::string> person_names;
  for_each_map(r, "people", "scripted people", [&](Reader& p, std::size_t i) {
    PersonSpec ps;
    ps.name = p.get_string("name", "person" + std::to_string(i), "name (ground truth)");
    if (!person_names.insert(ps.name).second) p.fail("name", "duplicate person '" + ps.name + "'");
    ps.height_m = p.get_double("height_m", 1.75, 1.45, 2.0, "m", "body height");
    const double def_sw = 0.245 * ps.height_m;
    ps.shoulder_width_m = p.get_double("shoulder_width_m", def_sw, 0.3, 0.6, "m", "shoulder width (default 0.245 * height)");
    ps.girth_scale = p.get_double("girth_scale", 1.0, 0.7, 1.5, "", "build: torso depth/width and limb thickness scale");
    ps.face = p.get_string("face", "", "face photo: asset name (astronaut, grace_hopper, ...) or file relative to the scenario; '' = picked per person");
    ps.shirt = read_rgb(p, "shirt_rgb", {160, 60, 60}, "shirt");
    ps.trousers = read_rgb(p, "trousers_rgb", {30, 40, 60}, "trousers");
    ps.hair = read_rgb(p, "hair_rgb", {50, 40, 30}, "hair");
    ps.skin = read_rgb(p, "skin_rgb", {210, 170, 150}, "skin");
    ps.clothing_reflectivity = static_cast<float>(
        p.get_double("clothing_reflectivity", 0.5, 0.02, 1.0, "", "near-infrared reflectivity of clothes"));
    ps.pointing_error_deg = p.get_double("pointing_error_deg", 5.0, 0.0, 45.0, "deg",
                                         "sd of the per-gesture angular error around the eye-target line");
    ps.right_handed = p.get_bool("right_handed", true, "gestures with the right hand");
    ps.start_m = vec2(p.get_doubles("start_m", {3, 0}, 2, "m", "start position (world)"));
    ps.start_yaw_rad = p.get_double("start_yaw_rad", kPi, -2 * kPi, 2 * kPi, "rad", "start heading (world)");
    ps.enter_time_s = p.get_double("enter_s", 0.0, 0.0, 86400, "s", "time the person appears");
    for_each_map(p, "script", "actions in order", [&](Reader& e, std::size_t) {
      ps.script.push_back(read_action(e, target_names, object_names));
    });
    sc.people.push_back(ps);
  });
  r.finish();
  return sc;
}

void add_wall(Scene& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double height_m, double thickness_m,
              const Material& m) {
  const Eigen::Vector2d d = b - a, c = 0.5 * (a + b);
  add_box(s, planar_pose(c.x(), c.y(), height_m / 2, std::atan2(d.y(), d.x())), {d.norm(), thickness_m, height_m}, m);
}

}  // namespace att::sim
