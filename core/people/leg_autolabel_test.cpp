#include "core/people/leg_autolabel.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "core/people/synthetic_scan.hpp"

namespace att::core::people {
namespace {

// A room seen by a stationary scanner at the reference resolution: a back wall, a box
// that never moves, and over 60 scans (10 Hz) a person (two legs) who walks 2 m across
// and then stands still for 4 s.
std::vector<hal::LaserScan> room(int scans) {
  std::vector<hal::LaserScan> out;
  for (int k = 0; k < scans; ++k) {
    synth::World w;
    w.lines.push_back({{4.0, -4.0}, {4.0, 4.0}});
    w.circles.push_back({{2.5, -1.5}, 0.1});  // the box-like obstacle (leg-sized, static)
    const double t = 0.1 * k;
    const double y = t < 2.0 ? -1.0 + t : 1.0;  // walks 2 m in 2 s, then stands
    w.circles.push_back({{1.5, y - 0.12}, 0.06});
    w.circles.push_back({{1.5, y + 0.12}, 0.06});
    hal::LaserScan s = synth::render(w, 768, -0.75 * 3.14159265358979, kReferenceIncrement_rad, 0.0, 1, 11.0);
    s.header.stamp = hal::Time(std::chrono::milliseconds(100 * k));
    out.push_back(s);
  }
  return out;
}

TEST(LegAutoLabel, MovingPersonIsLabelledStaticObjectIsNot) {
  const auto scans = room(60);
  AutoLabelParams a;
  const auto labels = auto_label_people(scans, LegDetectorParams{}, a);
  int person_walk = 0, person_stand_early = 0, person_stand_late = 0, box = 0, other = 0, other_ok = 0;
  for (const auto& l : labels) {
    const double t = 0.1 * static_cast<double>(l.scan);
    const bool near_person = std::abs(l.position_m.x() - 1.5) < 0.2;
    const bool near_box = (l.position_m - Eigen::Vector2d(2.5, -1.5)).norm() < 0.3;
    if (near_box) box += l.label != 0 ? 1 : 0;  // background (it never moves: inside the background)
    else if (near_person && l.label > 0) (t < 2.0 ? person_walk : t < 3.5 ? person_stand_early : t >= 4.0 ? person_stand_late : other_ok) += 1;
    else if (!near_person) other += l.label > 0 ? 1 : 0;
  }
  EXPECT_EQ(box, 0);
  EXPECT_EQ(other, 0);             // the wall is background
  EXPECT_GE(person_walk, 2 * 18);  // both legs in (nearly) every walking scan
  EXPECT_GE(person_stand_early, 2 * 12);  // standing, within 2 s of the motion
  EXPECT_EQ(person_stand_late, 0);        // standing longer: left out (could be an object)
}

TEST(LegAutoLabel, NoScansNoLabels) {
  EXPECT_TRUE(auto_label_people({}, LegDetectorParams{}, AutoLabelParams{}).empty());
  auto scans = room(2);
  scans[1].ranges_m.pop_back();
  EXPECT_THROW(auto_label_people(scans, LegDetectorParams{}, AutoLabelParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace att::core::people
