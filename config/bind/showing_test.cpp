#include "config/bind/showing.hpp"

#include <gtest/gtest.h>

namespace att::config {
namespace {

TEST(ConfigShowing, DefaultsAreThePapersAndKeysAreRead) {
  ShowingConfig c;
  Reader empty(YAML::Node(), "test.yaml");
  read(empty, c);
  empty.finish();
  EXPECT_DOUBLE_EQ(c.params.segment.max_distance_m, 2.0);  // paper IV-1
  const YAML::Node n = YAML::Load(
      "database: /tmp/db.yml.gz\n"
      "segment: {max_distance_m: 1.5, max_object_size_m: 0.5}\n"
      "track: {hold_time_s: 1.0}\n"
      "recognise: {min_inliers: 12}\n");
  Reader r(n, "test.yaml");
  read(r, c);
  r.finish();
  EXPECT_EQ(c.database_path, "/tmp/db.yml.gz");
  EXPECT_DOUBLE_EQ(c.params.segment.max_distance_m, 1.5);
  EXPECT_DOUBLE_EQ(c.params.segment.max_object_size_m, 0.5);
  EXPECT_DOUBLE_EQ(c.params.track.hold_time_s, 1.0);
  EXPECT_EQ(c.params.recognise.min_inliers, 12);
}

TEST(ConfigShowing, UnknownKeysAndBadRangesAreErrors) {
  ShowingConfig c;
  {
    Reader r(YAML::Load("segment: {max_distanse_m: 1.5}\n"), "test.yaml");
    EXPECT_THROW(read(r, c), ConfigError);
  }
  {
    Reader r(YAML::Load("segment: {min_object_size_m: 0.5, max_object_size_m: 0.2}\n"), "test.yaml");
    EXPECT_THROW(read(r, c), ConfigError);
  }
}

}  // namespace
}  // namespace att::config
