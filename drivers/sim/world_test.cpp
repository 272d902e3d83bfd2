#include "drivers/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>
#include <nlohmann/json.hpp>

#include "drivers/sim/people.hpp"

namespace att::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Scenario from_yaml(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "att_sim_world_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return load_scenario(p.string());
}

// A person walks towards the robot along the x axis, stops, points, shows, stands.
const char* kScript = R"(name: w
seed: 5
duration_s: 20
targets:
  - {name: left_high, position_m: [1.5, 2.5, 1.5]}
  - {name: floor, position_m: [2.5, -1.5, 0.0]}
objects:
  - {name: cereal, shape: box, size_m: [0.07, 0.19, 0.28]}
people:
  - name: walker
    height_m: 1.75
    pointing_error_deg: 6
    start_m: [6, 0]
    start_yaw_rad: 3.14159265
    script:
      - walk: {to_m: [[2.5, 0]], speed_m_s: 1.0}
      - point: {target: left_high, preparation_s: 1, hold_s: 2, retraction_s: 1}
      - point: {target: floor}
      - show: {object: cereal, duration_s: 4}
      - stand: {duration_s: 2}
)";

/// Clusters of consecutive valid beams closer than max_r.
std::vector<std::pair<std::size_t, std::size_t>> clusters(const hal::LaserScan& s, double max_r) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  bool in = false;
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
    const bool hit = s.valid(i) && s.ranges_m[i] < max_r;
    if (hit && (!in || std::abs(s.ranges_m[i] - s.ranges_m[i - 1]) > 0.1)) {
      out.push_back({i, i});
      in = true;
    } else if (hit) {
      out.back().second = i;
    } else {
      in = false;
    }
  }
  return out;
}

double width_of(const hal::LaserScan& s, std::pair<std::size_t, std::size_t> c) {
  auto pt = [&](std::size_t i) {
    return Eigen::Vector2d(s.ranges_m[i] * std::cos(s.angle(i)), s.ranges_m[i] * std::sin(s.angle(i)));
  };
  return (pt(c.second) - pt(c.first)).norm();
}

TEST(SimWorld, LegsSwingWhileWalking) {
  const Scenario sc = from_yaml("legs.yaml", kScript);
  RobotTrajectory robot(sc.robot_start, sc.robot_motion);
  PersonModel pm(sc, 0, robot);
  // Trouser legs: real ones at 24 cm are 0.12-0.17 m across (leg_tracker data, median
  // segment width 0.139 m; docs/people.md).
  const double r = pm.dims().shank_radius;
  EXPECT_GE(2 * r, 0.12);
  EXPECT_LE(2 * r, 0.17);
  // Cross-sections of the two shanks with the plane z = 0.24 m.
  auto cut = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const double u = (0.24 - a.z()) / (b.z() - a.z());
    return Eigen::Vector3d(a + u * (b - a));
  };
  double fore_min = 1e9, fore_max = -1e9;
  for (double s = 0.8; s < 3.0; s += 0.02) {  // walking (3.5 m at 1 m/s)
    const BodyPose b = pm.pose(s);
    ASSERT_TRUE(b.present);
    const Eigen::Vector3d l = cut(b.knee[0], b.ankle[0]), rr = cut(b.knee[1], b.ankle[1]);
    const Eigen::Vector3d f(std::cos(b.yaw), std::sin(b.yaw), 0);
    EXPECT_GT((l - rr).head<2>().norm(), 2 * r) << "legs must stay two separate circles at s=" << s;
    const double fore = (l - rr).dot(f);
    fore_min = std::min(fore_min, fore);
    fore_max = std::max(fore_max, fore);
  }
  EXPECT_LT(fore_min, -0.2);  // each leg is ahead in turn
  EXPECT_GT(fore_max, 0.2);
  // Standing: legs side by side.
  const BodyPose st = pm.pose(19.5);
  EXPECT_LT(std::abs((cut(st.knee[0], st.ankle[0]) - cut(st.knee[1], st.ankle[1])).dot(
                Eigen::Vector3d(std::cos(st.yaw), std::sin(st.yaw), 0))),
            0.02);
}

TEST(SimWorld, LowLaserSeesTwoLegsHighLaserOneTorso) {
  const Scenario sc = from_yaml("laser.yaml", kScript);
  SensorProfiles sp;
  World w(sc, hal::RobotGeometry{}, sp);
  hal::LaserScan scan;
  int two = 0, n = 0;
  std::vector<double> centres;
  for (double s = 0.8; s < 3.0; s += 0.1, ++n) {
    w.render_laser(w.stamp_at(s), 0, static_cast<std::uint64_t>(n), scan);
    const auto c = clusters(scan, 8.0);
    if (c.size() == 2) {
      ++two;
      for (const auto& cl : c) {
        EXPECT_GT(width_of(scan, cl), 0.08);
        EXPECT_LT(width_of(scan, cl), 0.19);
      }
    }
    centres.push_back(scan.ranges_m[c.front().first]);
  }
  EXPECT_GE(two, n - 2);  // walking straight at the laser: both legs visible
  EXPECT_GT(centres.front() - centres.back(), 1.5);  // and they approach
  w.render_laser(w.stamp_at(19.5), 1, 0, scan);
  const auto c = clusters(scan, 8.0);
  ASSERT_GE(c.size(), 1u);
  double widest = 0;
  for (const auto& cl : c) widest = std::max(widest, width_of(scan, cl));
  EXPECT_GT(widest, 0.30);
  EXPECT_LT(widest, 0.50);
}

TEST(SimWorld, LaserCrossSectionsAcrossBodyHeights) {
  // Standing 2 m in front of the robot, side on (yaw 90 deg) and facing it (yaw 180 deg).
  for (double h : {1.50, 1.75, 1.95}) {
    for (double yaw : {1.5708, 3.14159}) {
      const std::string y = "name: h\npeople:\n  - {height_m: " + std::to_string(h) +
                            ", start_m: [2.2, 0], start_yaw_rad: " + std::to_string(yaw) + "}\n";
      const Scenario sc = from_yaml("h.yaml", y);
      SensorProfiles sp;
      sp.laser_low.noise_sd_m = sp.laser_high.noise_sd_m = 0;
      World w(sc, hal::RobotGeometry{}, sp);
      hal::LaserScan low, high;
      w.render_laser(w.stamp_at(1), 0, 0, low);
      w.render_laser(w.stamp_at(1), 1, 0, high);
      const auto legs = clusters(low, 8.0);
      double torso = 0;
      for (const auto& c : clusters(high, 8.0)) torso = std::max(torso, width_of(high, c));
      std::cout << "height " << h << " yaw " << yaw << ": legs";
      for (const auto& c : legs) std::cout << " " << width_of(low, c);
      std::cout << ", widest 0.8 m cluster " << torso << "\n";
      if (yaw > 3) {  // facing: two legs side by side, touching or nearly (trousers)
        ASSERT_GE(legs.size(), 1u) << h;
        ASSERT_LE(legs.size(), 2u) << h;
        if (legs.size() == 2) {
          for (const auto& c : legs) {
            EXPECT_GT(width_of(low, c), 0.07) << h;
            EXPECT_LT(width_of(low, c), 0.20) << h;
          }
        } else {  // one segment: both trouser legs, 0.25-0.42 m across
          EXPECT_GT(width_of(low, legs[0]), 0.25) << h;
          EXPECT_LT(width_of(low, legs[0]), 0.42) << h;
        }
        EXPECT_GT(torso, 0.30) << h;  // chord of the first and last hit: a little under the width
        EXPECT_LT(torso, 0.50) << h;
      } else {  // side on: legs one behind the other, torso depth
        EXPECT_GE(legs.size(), 1u) << h;
        EXPECT_GT(torso, 0.17) << h;
        EXPECT_LT(torso, 0.35) << h;
      }
    }
  }
}

TEST(SimWorld, TrouserLegsAreWiderAcrossThanDeep) {
  // Real leg segments are flatter than a circle of their width (docs/people.md): the
  // trouser legs are ellipses wider across the body than deep, so a leg seen from the
  // side (the deep axis across the beams) is narrower than seen from the front (equal
  // for the old circular legs), and seen from the front it is shallow. Several people
  // (seeds), noise-free laser, standing 2.2 m away.
  int front = 0, side = 0;
  double front_w = 0, side_w = 0;
  for (int seed = 1; seed <= 4; ++seed) {
    for (double yaw : {3.14159, 1.5708}) {
      const std::string y = "name: f\nseed: " + std::to_string(seed) +
                            "\npeople:\n  - {start_m: [2.2, 0], start_yaw_rad: " + std::to_string(yaw) + "}\n";
      SensorProfiles sp;
      sp.laser_low.noise_sd_m = 0;
      World w(from_yaml("f.yaml", y), hal::RobotGeometry{}, sp);
      hal::LaserScan low;
      w.render_laser(w.stamp_at(1), 0, 0, low);
      for (const auto& c : clusters(low, 8.0)) {
        const double wd = width_of(low, c);
        if (wd > 0.22 || c.second - c.first < 8) continue;  // both legs in one segment, or a sliver
        auto pt = [&](std::size_t i) {
          return Eigen::Vector2d(low.ranges_m[i] * std::cos(low.angle(i)), low.ranges_m[i] * std::sin(low.angle(i)));
        };
        const Eigen::Vector2d a = pt(c.first), b = pt(c.second), u = (b - a).normalized();
        double depth = 0;
        for (std::size_t i = c.first; i <= c.second; ++i) {
          const Eigen::Vector2d q = pt(i) - a;
          depth = std::max(depth, std::abs(q.x() * u.y() - q.y() * u.x()));
        }
        if (yaw > 3) {
          EXPECT_LT(depth / wd, 0.45) << "seed " << seed;  // (a circle's visible arc: ~0.35-0.5)
          front_w += wd;
          ++front;
        } else {
          side_w += wd;
          ++side;
        }
      }
    }
  }
  ASSERT_GE(front, 4);  // at least one separate leg per person seen from the front
  ASSERT_GE(side, 4);   // the nearer leg, side on
  EXPECT_LT(side_w / side, front_w / front - 0.02);
}

TEST(SimWorld, PointingHoldPutsTheFingertipOnTheEyeTargetLineWithinTheError) {
  const Scenario sc = from_yaml("point.yaml", kScript);
  World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  RobotTrajectory robot(sc.robot_start, sc.robot_motion);
  PersonModel pm(sc, 0, robot);
  const double sigma = 6 * kPi / 180;
  int holds = 0;
  std::set<std::string> seen;
  std::map<GesturePhase, int> phases;
  for (double s = 3.0; s < 14.0; s += 0.05) {
    const GroundTruth g = w.ground_truth(w.stamp_at(s));
    const PersonTruth& p = g.persons.at(0);
    phases[p.phase]++;
    if (p.phase != GesturePhase::kHold || p.pointed_target.empty()) continue;
    ++holds;
    seen.insert(p.pointed_target);
    const auto& T = sc.targets[p.pointed_target == "floor" ? 1 : 0].position_m;
    const Eigen::Vector3d eh = (p.fingertip_m - p.eye_m).normalized();
    const Eigen::Vector3d et = (T - p.eye_m).normalized();
    const double err = std::acos(std::clamp(eh.dot(et), -1.0, 1.0));
    EXPECT_LT(err, 3.5 * sigma) << "s=" << s;
    EXPECT_NEAR(err, pm.pointing_error_rad(s), 1e-3) << "the drawn error is the one applied";
    EXPECT_NEAR(eh.dot(p.pointing_direction), 1.0, 1e-6);
    // Elbow->hand (forearm) deviates from eye->hand, as in the paper.
    const Eigen::Vector3d elh = (p.hand_m - p.elbow_m).normalized();
    EXPECT_GT(std::acos(std::clamp(elh.dot(eh), -1.0, 1.0)), 1.0 * kPi / 180);
    // Arm is extended: fingertip far from the shoulder, and the head looks at the target.
    EXPECT_GT((p.fingertip_m - p.shoulder_m).norm(), 0.5);
    EXPECT_FALSE(p.face_towards_robot);
  }
  EXPECT_GT(holds, 20);
  EXPECT_EQ(seen.size(), 2u);
  EXPECT_GT(phases[GesturePhase::kPreparation], 5);
  EXPECT_GT(phases[GesturePhase::kRetraction], 5);
}

TEST(SimWorld, ShownObjectIsHeldInFrontOfTheChestTowardsTheRobot) {
  const Scenario sc = from_yaml("show.yaml", kScript);
  World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  int holds = 0;
  for (double s = 3.0; s < 20.0; s += 0.1) {
    const PersonTruth p = w.ground_truth(w.stamp_at(s)).persons.at(0);
    if (p.shown_object.empty() || p.phase != GesturePhase::kHold) continue;
    ++holds;
    const Eigen::Vector2d chest = p.position_m.head<2>();
    const Eigen::Vector2d obj = p.shown_object_m.head<2>();
    EXPECT_GE((obj - chest).norm(), 0.29);
    EXPECT_LE((obj - chest).norm(), 0.46);
    EXPECT_LT(obj.x(), chest.x());  // towards the robot at the origin
    EXPECT_GT(p.shown_object_m.z(), 0.9);
    EXPECT_LT(p.shown_object_m.z(), 1.5);
    EXPECT_TRUE(p.face_towards_robot);
    const Scene scene = w.scene(w.stamp_at(s));
    bool found = false;
    for (const auto& b : scene.boxes) found = found || (b.pose.translation() - p.shown_object_m).norm() < 1e-9;
    EXPECT_TRUE(found) << "the held object is in the scene";
  }
  EXPECT_GT(holds, 5);
}

TEST(SimWorld, HeadsCarryFacesFrontalProfileOrNone) {
  const Scenario sc = from_yaml("face.yaml", kScript);
  World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  const hal::Time t = w.stamp_at(19.5);  // standing, facing -x (towards the robot)
  const Eigen::Vector3d head = w.ground_truth(t).persons[0].head_m;
  auto head_of = [&](const Scene& s) { return s.ellipsoids.back(); };
  const Ellipsoid front = head_of(w.scene_for_view(t, head + Eigen::Vector3d(-2, 0, 0)));
  const Ellipsoid side = head_of(w.scene_for_view(t, head + Eigen::Vector3d(0, 2, 0)));
  const Ellipsoid other = head_of(w.scene_for_view(t, head + Eigen::Vector3d(0, -2, 0)));
  const Ellipsoid back = head_of(w.scene_for_view(t, head + Eigen::Vector3d(2, 0, 0)));
  ASSERT_NE(front.face_texture, nullptr);
  EXPECT_GT(front.face_texture->width, 32);
  ASSERT_NE(side.face_texture, nullptr);
  ASSERT_NE(other.face_texture, nullptr);
  EXPECT_NE(side.face_texture, front.face_texture);
  EXPECT_NE(side.face_texture, other.face_texture);  // mirrored for the other side
  EXPECT_EQ(back.face_texture, nullptr);
  // Profile heads are re-expressed so that +x faces the viewer; the solid is the same.
  EXPECT_GT((side.pose.linear().col(0)).dot(Eigen::Vector3d(0, 1, 0)), 0.99);
  EXPECT_NEAR(side.radii_m.x(), front.radii_m.y(), 1e-12);
}

TEST(SimWorld, DifferentPeopleGetDifferentFaces) {
  std::string y = "name: f\npeople:\n";
  for (int i = 0; i < 4; ++i) y += "  - {start_m: [" + std::to_string(2 + i) + ", 0]}\n";
  const Scenario sc = from_yaml("faces.yaml", y);
  World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  const Scene s = w.scene(w.stamp_at(1));
  std::set<const Texture*> faces;
  for (const auto& e : s.ellipsoids) {
    if (e.face_texture) faces.insert(e.face_texture);
  }
  EXPECT_EQ(faces.size(), 4u);
}

TEST(SimWorld, DeterministicAcrossWorldsAndSeeds) {
  const Scenario sc = from_yaml("det.yaml", kScript);
  World a(sc, hal::RobotGeometry{}, SensorProfiles{});
  World b(sc, hal::RobotGeometry{}, SensorProfiles{});
  Scenario sc2 = sc;
  sc2.seed = 6;
  World c(sc2, hal::RobotGeometry{}, SensorProfiles{});
  hal::LaserScan sa, sb, sc_;
  for (std::uint64_t k = 0; k < 40; ++k) {
    const hal::Time t = a.stamp_at(0.025 * static_cast<double>(k) * 10);
    a.render_laser(t, 0, k, sa);
    b.render_laser(t, 0, k, sb);
    c.render_laser(t, 0, k, sc_);
    ASSERT_EQ(0, std::memcmp(sa.ranges_m.data(), sb.ranges_m.data(), sa.ranges_m.size() * sizeof(float))) << k;
    EXPECT_NE(0, std::memcmp(sa.ranges_m.data(), sc_.ranges_m.data(), sa.ranges_m.size() * sizeof(float))) << k;
    EXPECT_EQ(a.ground_truth(t).to_json(), b.ground_truth(t).to_json());
  }
  // Noise differs from scan to scan (seq) too.
  a.render_laser(a.stamp_at(1), 0, 1, sa);
  a.render_laser(a.stamp_at(1), 0, 2, sb);
  EXPECT_NE(0, std::memcmp(sa.ranges_m.data(), sb.ranges_m.data(), sa.ranges_m.size() * sizeof(float)));
}

TEST(SimWorld, SameBytesWhateverTheThreadInterleaving) {
  const Scenario sc = from_yaml("threads.yaml", kScript);
  const World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  constexpr int kScans = 60;
  auto render = [&](int k, hal::LaserScan& out) {
    w.render_laser(w.stamp_at(0.1 * k), k % 2, static_cast<std::uint64_t>(k), out);
  };
  std::vector<std::vector<float>> serial(kScans), parallel(kScans);
  hal::LaserScan s;
  for (int k = 0; k < kScans; ++k) {
    render(k, s);
    serial[static_cast<std::size_t>(k)] = s.ranges_m;
  }
  // Two threads, opposite orders, sharing the World.
  std::thread a([&] {
    hal::LaserScan x;
    for (int k = 0; k < kScans; k += 2) {
      render(k, x);
      parallel[static_cast<std::size_t>(k)] = x.ranges_m;
    }
  });
  std::thread b([&] {
    hal::LaserScan x;
    for (int k = kScans - 1; k >= 1; k -= 2) {
      render(k, x);
      parallel[static_cast<std::size_t>(k)] = x.ranges_m;
    }
  });
  a.join();
  b.join();
  for (int k = 0; k < kScans; ++k) {
    const auto& p = parallel[static_cast<std::size_t>(k)];
    const auto& q = serial[static_cast<std::size_t>(k)];
    ASSERT_EQ(p.size(), q.size());
    EXPECT_EQ(0, std::memcmp(p.data(), q.data(), p.size() * sizeof(float))) << k;
  }
}

TEST(SimWorld, RobotMotionAndOdometryDrift) {
  std::string y = "name: r\nrobot:\n  odometry_drift: 0.1\n  motion:\n"
                  "    - {start_s: 0, duration_s: 2, vx_m_s: 0.5}\n"
                  "    - {start_s: 2, duration_s: 1, wz_rad_s: 1.5707963}\n";
  const Scenario sc = from_yaml("robot.yaml", y);
  World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  const Eigen::Isometry3d p = w.base_pose(w.stamp_at(5));
  EXPECT_NEAR(p.translation().x(), 1.0, 1e-9);
  EXPECT_NEAR(std::atan2(p.linear()(1, 0), p.linear()(0, 0)), kPi / 2, 1e-6);
  const hal::Odometry o = w.odometry(w.stamp_at(5), 3);
  EXPECT_EQ(o.header.seq, 3u);
  const double lin_err = std::abs(o.x_m - 1.0);
  EXPECT_GT(lin_err, 0.1 * 0.5 - 1e-9);
  EXPECT_LT(lin_err, 0.1 + 1e-9);
  EXPECT_NEAR(w.odometry(w.stamp_at(1), 0).vx_m_s, 0.5 * (o.x_m / 1.0), 1e-9);
}

TEST(SimWorld, GroundTruthJsonLine) {
  const Scenario sc = from_yaml("json.yaml", kScript);
  World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  const std::string line = w.ground_truth(w.stamp_at(5.5)).to_json();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const auto j = nlohmann::json::parse(line);
  EXPECT_NEAR(j["t_s"].get<double>(), 5.5, 1e-9);
  ASSERT_EQ(j["persons"].size(), 1u);
  const auto& p = j["persons"][0];
  EXPECT_TRUE(p["present"].get<bool>());
  EXPECT_EQ(p["fingertip_m"].size(), 3u);
  EXPECT_EQ(p["phase"].get<std::string>(), "hold");
  EXPECT_EQ(p["pointed_target"].get<std::string>(), "left_high");
}

TEST(SimWorld, PeopleEnterAndLeave) {
  std::string y = "name: l\npeople:\n  - start_m: [3, 0]\n    enter_s: 2\n    script:\n"
                  "      - leave: {to_m: [[4, 0]], speed_m_s: 1}\n";
  const Scenario sc = from_yaml("leave.yaml", y);
  World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  EXPECT_FALSE(w.ground_truth(w.stamp_at(1)).persons[0].present);
  EXPECT_TRUE(w.ground_truth(w.stamp_at(2.5)).persons[0].present);
  EXPECT_FALSE(w.ground_truth(w.stamp_at(3.5)).persons[0].present);
  EXPECT_TRUE(w.scene(w.stamp_at(3.5)).ellipsoids.empty());
  const auto v = w.ground_truth(w.stamp_at(2.5)).persons[0].velocity_m_s;
  EXPECT_NEAR(v.x(), 1.0, 1e-6);
}

}  // namespace
}  // namespace att::sim
