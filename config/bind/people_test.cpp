#include "config/bind/people.hpp"

#include <gtest/gtest.h>

namespace att::config {
namespace {

TEST(ConfigPeople, DefaultsAndOverrides) {
  PeopleDetectionParams p;
  const YAML::Node n = YAML::Load("{leg_model: m.yaml, legs: {segment_jump_m: 0.2}, torso: {max_width_m: 0.7}}");
  Reader r(n, "people.yaml");
  read(r, p);
  r.finish();
  EXPECT_EQ(p.leg_model, "m.yaml");
  EXPECT_DOUBLE_EQ(p.legs.segment_jump_m, 0.2);
  EXPECT_DOUBLE_EQ(p.legs.confidence_threshold, core::people::LegDetectorParams{}.confidence_threshold);
  EXPECT_DOUBLE_EQ(p.torso.max_width_m, 0.7);
}

TEST(ConfigPeople, RejectsUnknownAndOutOfRange) {
  PeopleDetectionParams p;
  {
    Reader r(YAML::Load("{legs: {segmnet_jump_m: 0.2}}"), "people.yaml");
    EXPECT_THROW(read(r, p), ConfigError);
  }
  {
    Reader r(YAML::Load("{torso: {min_width_m: 0.5, max_width_m: 0.3}}"), "people.yaml");
    EXPECT_THROW(read(r, p), ConfigError);
  }
  {
    Reader r(YAML::Load("{legs: {confidence_threshold: 1.5}}"), "people.yaml");
    EXPECT_THROW(read(r, p), ConfigError);
  }
}

}  // namespace
}  // namespace att::config
