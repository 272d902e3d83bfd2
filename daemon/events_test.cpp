#include "daemon/events.hpp"

#include <gtest/gtest.h>

using namespace att::daemon;

TEST(Events, PointingJson) {
  const auto t0 = att::hal::Clock::now();
  Event e;
  e.kind = EventKind::kPointing;
  e.stamp = t0 + std::chrono::milliseconds(1500);
  e.person_id = 3;
  e.name.set("shelf");
  e.x_m = 1.0, e.y_m = 2.0, e.z_m = 0.8;
  e.angle_rad = 0.1;
  e.seq = 42;
  const auto j = to_json(e, t0);
  EXPECT_EQ(j["event"], "pointing");
  EXPECT_EQ(j["seq"], 42);
  EXPECT_EQ(j["target"], "shelf");
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), 1.5);
  EXPECT_NEAR(j["angle_deg"].get<double>(), 5.73, 0.01);
  EXPECT_EQ(std::string(topic(e.kind)), "pointing");
  EXPECT_NE(to_line(e, t0).find("points at shelf"), std::string::npos);
}

TEST(Events, FixedTextTruncatesSafely) {
  FixedText<8> t;
  t.set("0123456789");
  EXPECT_EQ(t.view(), "0123456");
}

TEST(Events, FaultTopic) {
  Event e;
  e.kind = EventKind::kDriverFault;
  e.name.set("laser_low");
  e.detail.set("device off");
  const auto j = to_json(e, e.stamp);
  EXPECT_EQ(j["device"], "laser_low");
  EXPECT_EQ(j["reason"], "device off");
  EXPECT_EQ(std::string(topic(e.kind)), "faults");
}
