#include "drivers/sim/rooms.hpp"

#include <gtest/gtest.h>

namespace att::sim {
namespace {

TEST(Rooms, PlainRoomHasFourWallsAroundTheGivenArea) {
  const Scenario sc = plain_room("r", 7, -1.5, 4.0, 2.5);
  EXPECT_EQ(sc.name, "r");
  EXPECT_EQ(sc.seed, 7u);
  ASSERT_EQ(sc.room.boxes.size(), 4u);
  EXPECT_TRUE(sc.people.empty());
  EXPECT_TRUE(sc.objects.empty());
  // Each wall's centre lies on one side of the rectangle, 1.25 m up; lengths 5.5 / 5 m.
  int x_sides = 0, y_sides = 0;
  for (const Box& b : sc.room.boxes) {
    const Eigen::Vector3d c = b.pose.translation();
    EXPECT_NEAR(c.z(), 1.25, 1e-9);
    EXPECT_NEAR(2 * b.half_extents_m.z(), 2.5, 1e-9);
    if (std::abs(std::abs(c.y()) - 2.5) < 1e-9) {
      ++y_sides;
      EXPECT_NEAR(2 * b.half_extents_m.x(), 5.5, 1e-9);
      EXPECT_NEAR(c.x(), 1.25, 1e-9);
    } else {
      ++x_sides;
      EXPECT_TRUE(std::abs(c.x() + 1.5) < 1e-9 || std::abs(c.x() - 4.0) < 1e-9) << c.transpose();
      EXPECT_NEAR(2 * b.half_extents_m.x(), 5.0, 1e-9);
    }
  }
  EXPECT_EQ(x_sides, 2);
  EXPECT_EQ(y_sides, 2);
}

TEST(Rooms, ShowScriptStandsThenShowsEachObject) {
  PersonSpec p;
  const double t = add_show_script(p, {"cola", "milk"}, 1.5, 4.0, 1.0);
  EXPECT_DOUBLE_EQ(t, 1.5 + 2 * 5.0);
  ASSERT_EQ(p.script.size(), 5u);
  EXPECT_EQ(p.script[0].kind, Action::Kind::kStand);
  EXPECT_DOUBLE_EQ(p.script[0].duration_s, 1.5);
  EXPECT_EQ(p.script[1].kind, Action::Kind::kShow);
  EXPECT_EQ(p.script[1].object, "cola");
  EXPECT_DOUBLE_EQ(p.script[1].duration_s, 4.0);
  EXPECT_EQ(p.script[2].kind, Action::Kind::kStand);
  EXPECT_DOUBLE_EQ(p.script[2].duration_s, 1.0);
  EXPECT_EQ(p.script[3].object, "milk");
  EXPECT_EQ(p.script[4].kind, Action::Kind::kStand);
  // Appends: a second call keeps the first script.
  add_show_script(p, {"chips"});
  EXPECT_EQ(p.script.size(), 8u);
  EXPECT_EQ(p.script[6].object, "chips");
}

}  // namespace
}  // namespace att::sim
