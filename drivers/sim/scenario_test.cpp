#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "config/src/reader.hpp"
#include "drivers/sim/world.hpp"

namespace att::sim {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "att_sim_scenario_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string load_error(const std::string& name, const std::string& text) {
  const std::string path = write_temp(name, text);
  try {
    load_scenario(path);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"(name: t
seed: 3
duration_s: 12
targets:
  - {name: a, position_m: [2, 1, 0.8]}
objects:
  - {name: box1, shape: box, size_m: [0.07, 0.2, 0.3]}
room:
  walls:
    - {from_m: [-1, -2], to_m: [5, -2], height_m: 2.4}
  tables:
    - {centre_m: [3, 1]}
robot:
  start_m: [0.5, 0]
  start_yaw_rad: 0.1
  motion:
    - {start_s: 1, duration_s: 2, vx_m_s: 0.2}
people:
  - name: p
    height_m: 1.8
    start_m: [4, 0]
    script:
      - walk: {to_m: [[2, 0], [2, 0.5]], speed_m_s: 0.8}
      - point: {target: a, hold_s: 2}
      - show: {object: box1}
      - leave: {to_m: [[5, 3]]}
)";

TEST(SimScenario, LoadsAllSections) {
  const Scenario sc = load_scenario(write_temp("good.yaml", kGood));
  EXPECT_EQ(sc.name, "t");
  EXPECT_EQ(sc.seed, 3u);
  EXPECT_DOUBLE_EQ(sc.duration_s, 12);
  ASSERT_EQ(sc.targets.size(), 1u);
  EXPECT_EQ(sc.targets[0].position_m, Eigen::Vector3d(2, 1, 0.8));
  ASSERT_EQ(sc.objects.size(), 1u);
  EXPECT_NEAR(sc.objects[0].size_m.z(), 0.3, 1e-12);
  EXPECT_EQ(sc.room.boxes.size(), 2u);      // wall + table top
  EXPECT_EQ(sc.room.cylinders.size(), 4u);  // table legs
  EXPECT_NEAR(sc.robot_start.z(), 0.1, 1e-12);
  ASSERT_EQ(sc.robot_motion.size(), 1u);
  ASSERT_EQ(sc.people.size(), 1u);
  ASSERT_EQ(sc.people[0].script.size(), 4u);
  EXPECT_EQ(sc.people[0].script[0].waypoints.size(), 2u);
  EXPECT_EQ(sc.people[0].script[1].target, "a");
  EXPECT_DOUBLE_EQ(sc.people[0].script[1].hold_s, 2);
  EXPECT_EQ(sc.people[0].script[2].kind, Action::Kind::kShow);
  EXPECT_EQ(sc.people[0].script[3].kind, Action::Kind::kLeave);
}

TEST(SimScenario, UnknownKeyNamesFileLineAndKey) {
  std::string y = kGood;
  y.replace(y.find("    height_m: 1.8"), 17, "    heigth_m: 1.8");
  const std::string e = load_error("typo.yaml", y);
  EXPECT_NE(e.find("typo.yaml:20: key 'people[0].heigth_m': unknown key"), std::string::npos) << e;
}

TEST(SimScenario, OutOfRangeValueNamesFileLineAndKey) {
  std::string y = kGood;
  y.replace(y.find("height_m: 1.8"), 13, "height_m: 3.5");
  const std::string e = load_error("range.yaml", y);
  EXPECT_NE(e.find("range.yaml:20: key 'people[0].height_m'"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
}

TEST(SimScenario, UnknownTargetNamesTheActionKey) {
  std::string y = kGood;
  y.replace(y.find("target: a"), 9, "target: zz");
  const std::string e = load_error("target.yaml", y);
  EXPECT_NE(e.find("target.yaml:24: key 'people[0].script[1].point.target': unknown target 'zz'"), std::string::npos)
      << e;
}

TEST(SimScenario, UnknownKeyInsideAnAction) {
  std::string y = kGood;
  y.replace(y.find("speed_m_s: 0.8"), 14, "sped_m_s: 0.8");
  const std::string e = load_error("action.yaml", y);
  EXPECT_NE(e.find("action.yaml:23: key 'people[0].script[0].walk.sped_m_s': unknown key"), std::string::npos) << e;
}

TEST(SimScenario, TwoActionsInOneEntryAreRejected) {
  std::string y = kGood;
  y.replace(y.find("      - show: {object: box1}"), 28, "      - show: {object: box1}\n        stand: {}");
  const std::string e = load_error("two.yaml", y);
  EXPECT_NE(e.find("two.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("one action per script entry"), std::string::npos) << e;
}

TEST(SimScenario, SyntaxErrorNamesTheLine) {
  const std::string e = load_error("syntax.yaml", "name: x\npeople: [\n");
  EXPECT_NE(e.find("syntax.yaml:"), std::string::npos) << e;
}

TEST(SimScenario, MissingFileIsAClearError) {
  EXPECT_THROW(load_scenario("/nonexistent/none.yaml"), config::ConfigError);
}

TEST(SimScenario, EveryShippedScenarioLoadsAndRuns) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(std::string(ATT_SOURCE_ROOT) + "/config/scenarios")) {
    if (f.path().extension() != ".yaml") continue;
    SCOPED_TRACE(f.path().string());
    Scenario sc;
    ASSERT_NO_THROW(sc = load_scenario(f.path().string()));
    World w(sc, hal::RobotGeometry{}, SensorProfiles{});
    hal::LaserScan scan;
    for (double s = 0; s < sc.duration_s; s += 1.0) {
      w.render_laser(w.stamp_at(s), 0, 0, scan);
      w.render_laser(w.stamp_at(s), 1, 0, scan);
      const GroundTruth g = w.ground_truth(w.stamp_at(s));
      EXPECT_EQ(g.persons.size(), sc.people.size());
    }
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(SimScenario, ObjectTexturesComeFromTheTextureDirsOutsideTheDataTree) {
  // A scenario written outside config/scenarios/ has no ../objects/ next to it: its
  // cornflakes box is drawn as a name label unless a texture dir provides the image
  // (the daemon passes its data dirs' config/objects/), and the world says which.
  const std::string path = write_temp("own_room.yaml", R"(name: own
objects:
  - {name: cornflakes, shape: box, size_m: [0.07, 0.19, 0.28]}
  - {name: no_such_object, shape: box, size_m: [0.07, 0.19, 0.28]}
)");
  Scenario sc = load_scenario(path);
  {
    const World w(sc, hal::RobotGeometry{}, SensorProfiles{});
    EXPECT_EQ(w.label_textured_objects(), (std::vector<std::string>{"cornflakes", "no_such_object"}));
  }
  sc.texture_dirs = {"/nonexistent", std::string(ATT_SOURCE_ROOT) + "/config/objects"};
  const World w(sc, hal::RobotGeometry{}, SensorProfiles{});
  EXPECT_EQ(w.label_textured_objects(), std::vector<std::string>{"no_such_object"});
}

}  // namespace
}  // namespace att::sim
