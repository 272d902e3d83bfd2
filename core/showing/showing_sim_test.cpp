// End to end on the simulator (issue 6): a simulated person shows a known object and
// then one that is not in the database; the ToF frames and, on demand, the colour
// images of drivers/sim go through the ShowingPipeline. The events must name the known
// object (and "unknown" for the other), at the object's true position.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/showing/showing_pipeline.hpp"
#include "drivers/sim/lockstep.hpp"
#include "drivers/sim/rooms.hpp"
#include "drivers/sim/world.hpp"
#include "hal/geometry.hpp"

namespace att::core::showing {
namespace {

const std::string kObjects = std::string(ATT_SOURCE_ROOT) + "/config/objects";

struct Event {
  ShowingGesture g;
  std::string shown;             // ground truth at the event
  Eigen::Vector3d truth_m;       // true object centre (world = odom: the robot stands still)
};

class Visitor : public sim::LockstepVisitor {
 public:
  Visitor(const sim::World& w, sim::Lockstep& ls, ShowingPipeline& pipe) : w_(w), ls_(ls), pipe_(pipe) {}
  std::vector<Event> events;
  int frames_in_front = 0;

  void on_tof(const hal::TofFrame& f) override {
    const hal::Time t = f.header.stamp;
    const auto q = ls_.head().positions();
    const hal::RobotGeometry& g = w_.geometry();
    const Eigen::Isometry3d odom_T_base = hal::odom_to_base(w_.odometry(t, f.header.seq));
    const Eigen::Isometry3d base_T_tof = g.base_to_tof_optical(q);
    const Eigen::Isometry3d tof_T_colour = base_T_tof.inverse() * g.base_to_colour_optical(q);
    const sim::GroundTruth gt = w_.ground_truth(t);
    std::optional<Eigen::Vector3d> head;
    if (!gt.persons.empty() && gt.persons[0].present) head = gt.persons[0].head_m;
    const hal::ColourImage* colour = nullptr;
    if (pipe_.wants_colour()) {
      w_.render_colour(t, q, f.header.seq, colour_);
      colour_.header = f.header;
      colour = &colour_;
    }
    const auto ev = pipe_.process(f, colour, odom_T_base * base_T_tof, tof_T_colour, head);
    if (pipe_.gesture_in_progress()) ++frames_in_front;
    if (ev) events.push_back({*ev, gt.persons[0].shown_object, gt.persons[0].shown_object_m});
  }

 private:
  const sim::World& w_;
  sim::Lockstep& ls_;
  ShowingPipeline& pipe_;
  hal::ColourImage colour_;
};

sim::Scenario scenario(const std::vector<std::string>& shown) {
  sim::Scenario sc = sim::plain_room("showing_sim_test", 5);
  // Sizes as config/objects/objects.yaml.
  auto object = [&](const std::string& name, Eigen::Vector3d size) {
    sim::ObjectSpec o;
    o.name = name;
    o.shape = sim::ObjectSpec::Shape::kBox;
    o.size_m = size;
    o.texture = kObjects + "/" + name + ".png";
    sc.objects.push_back(o);
  };
  object("cornflakes", {0.070, 0.190, 0.280});
  object("detergent", {0.080, 0.160, 0.240});
  sim::PersonSpec p;
  p.name = "shower";
  p.height_m = 1.72;
  p.shirt = {60, 140, 40};
  p.start_m = Eigen::Vector2d(1.1, 0.05);
  p.start_yaw_rad = M_PI;
  sc.duration_s = sim::add_show_script(p, shown) + 0.5;
  sc.people.push_back(p);
  return sc;
}

std::vector<Event> run(const std::vector<std::string>& shown, int* frames_in_front = nullptr) {
  ShowingParams params;
  // A small database (keeps the test fast): detergent is not in it.
  const ObjectDatabase db = ObjectDatabase::from_folder(
      kObjects, params.recognise,
      {"detergent", "ketchup", "sponge", "muesli", "crackers", "orange_juice", "coffee", "lemonade", "chips", "rice",
       "pasta", "soap", "toothpaste"},
      {"cola"});
  const sim::Scenario sc = scenario(shown);
  sim::World world(sc, hal::RobotGeometry(), sim::SensorProfiles{});
  sim::LockstepOptions lo;
  lo.laser_low = lo.laser_high = lo.colour = lo.odometry = lo.joints = false;
  sim::Lockstep ls(world, lo);
  const sim::PersonSpec& ps = sc.people.front();
  hal::JointCommand cmd;
  cmd.target_rad = sim::aim_tof_at(world.geometry(), sim::show_region(ps));
  ls.head().command(cmd);
  ShowingPipeline pipe(params, db);
  Visitor v(world, ls, pipe);
  ls.run(v);
  if (frames_in_front) *frames_in_front = v.frames_in_front;
  return v.events;
}

TEST(ShowingSim, KnownObjectIsNamedAndUnknownObjectIsUnknown) {
  int frames = 0;
  const auto events = run({"cornflakes", "detergent"}, &frames);
  EXPECT_GT(frames, 30);
  ASSERT_EQ(events.size(), 2u);
  // 1: cornflakes, recognised, at its true position, with its size.
  const Event& a = events[0];
  EXPECT_EQ(a.shown, "cornflakes");
  EXPECT_EQ(a.g.object, "cornflakes");
  EXPECT_TRUE(a.g.known);
  EXPECT_TRUE(a.g.had_colour);
  EXPECT_LT((a.g.position_odom_m - a.truth_m).norm(), 0.10) << a.g.position_odom_m.transpose() << " vs "
                                                           << a.truth_m.transpose();
  EXPECT_NEAR(a.g.size_m[0], 0.28, 0.10);  // largest extent ~ the box height (+ hand)
  // 2: detergent is not in the database: unknown, but still placed and sized.
  const Event& b = events[1];
  EXPECT_EQ(b.shown, "detergent");
  EXPECT_EQ(b.g.object, "unknown");
  EXPECT_FALSE(b.g.known);
  EXPECT_FALSE(b.g.best_guess.empty());  // the best guess and its score are reported
  EXPECT_LT((b.g.position_odom_m - b.truth_m).norm(), 0.10);
}

}  // namespace
}  // namespace att::core::showing
