#include "config/bind/canopen.hpp"

#include <gtest/gtest.h>

using att::config::ConfigError;
using att::config::Reader;
using att::drivers::canopen::CanopenParams;

TEST(ConfigCanopen, DefaultsWhenEmpty) {
  Reader r(YAML::Load("{}"), "t.yaml");
  CanopenParams p;
  att::config::read(r, p);
  EXPECT_DOUBLE_EQ(p.sync_rate_hz, 100.0);
  EXPECT_EQ(p.joints[0].node_id, 1);
  EXPECT_EQ(p.joints[2].node_id, 3);
}

TEST(ConfigCanopen, ReadsJointsAndRejectsUnknownKeys) {
  Reader r(YAML::Load("interface: vcan0\nsync_rate_hz: 50\njoints:\n  neck_pan:\n    node_id: 9\n    counts_per_rad: -1000\n"),
           "t.yaml");
  CanopenParams p;
  att::config::read(r, p);
  EXPECT_EQ(p.interface, "vcan0");
  EXPECT_DOUBLE_EQ(p.sync_rate_hz, 50);
  EXPECT_EQ(p.joints[1].node_id, 9);
  EXPECT_DOUBLE_EQ(p.joints[1].counts_per_rad, -1000);

  Reader bad(YAML::Load("joints:\n  neck_pan:\n    nodeid: 9\n"), "t.yaml");
  CanopenParams q;
  EXPECT_THROW(att::config::read(bad, q), ConfigError);
  Reader range(YAML::Load("sync_rate_hz: 0\n"), "t.yaml");
  EXPECT_THROW(att::config::read(range, q), ConfigError);
}
