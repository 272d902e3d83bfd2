// The ros2: section and the domain id rule (ROS_DOMAIN_ID when domain_id is -1).
#include <gtest/gtest.h>

#include <cstdlib>

#include "daemon/sinks/ros2_params.hpp"

namespace {

using namespace att;

daemon::Ros2Params parse(const std::string& yaml) {
  config::Reader r(YAML::Load(yaml), "test.yaml");
  daemon::Ros2Params p;
  daemon::read(r, p);
  r.finish();
  return p;
}

TEST(Ros2Params, DefaultsAreOffAndHumble) {
  const auto p = parse("{}");
  EXPECT_FALSE(p.enabled);
  EXPECT_EQ(p.domain_id, -1);
  EXPECT_EQ(p.ns, "/");
  EXPECT_EQ(p.distribution, "humble");
  EXPECT_TRUE(p.dds_config.empty());
}

TEST(Ros2Params, BadValuesAreConfigErrors) {
  EXPECT_THROW(parse("{distribution: rolling}"), config::ConfigError);
  EXPECT_THROW(parse("{domain_id: 233}"), config::ConfigError);
  EXPECT_THROW(parse("{namespace: robot1}"), config::ConfigError);
  EXPECT_THROW(parse("{topics: [a]}"), config::ConfigError);  // unknown key
}

TEST(Ros2Params, FrameNames) {
  const auto d = parse("{}");
  EXPECT_EQ(d.laser_low_frame, "laser_low");
  EXPECT_EQ(d.tof_frame, "tof_optical");
  EXPECT_EQ(d.body_frame_prefix, "body_");
  const auto p = parse("{laser_high_frame: rear_laser, colour_frame: camera_color_optical_frame, "
                       "neck_tilt_frame: head_tilt, body_frame_prefix: person_}");
  EXPECT_EQ(p.laser_high_frame, "rear_laser");
  EXPECT_EQ(p.colour_frame, "camera_color_optical_frame");
  EXPECT_EQ(p.neck_tilt_frame, "head_tilt");
  EXPECT_EQ(p.body_frame_prefix, "person_");
  EXPECT_THROW(parse("{tof_frame: /tof}"), config::ConfigError);       // tf2: no leading /
  EXPECT_THROW(parse("{laser_low_frame: ''}"), config::ConfigError);
  EXPECT_THROW(parse("{odom_frame: 'my odom'}"), config::ConfigError);
}

TEST(Ros2Params, DomainIdFromTheConfigOrRosDomainId) {
  daemon::Ros2Params p;
  ::unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(daemon::effective_domain(p), 0);
  ::setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(daemon::effective_domain(p), 42);
  p.domain_id = 7;
  EXPECT_EQ(daemon::effective_domain(p), 7);  // the config wins
  p.domain_id = -1;
  ::setenv("ROS_DOMAIN_ID", "300", 1);
  EXPECT_THROW(daemon::effective_domain(p), std::runtime_error);
  ::setenv("ROS_DOMAIN_ID", "4x", 1);
  EXPECT_THROW(daemon::effective_domain(p), std::runtime_error);
  ::unsetenv("ROS_DOMAIN_ID");
}

}  // namespace
