#include <gtest/gtest.h>

#include "config/bind/gaze.hpp"
#include "config/bind/tracking.hpp"
#include "config/bind/verify.hpp"

namespace att::config {
namespace {

TEST(ConfigTracking, DefaultsAndOverrides) {
  core::tracking::TrackerParams p;
  Reader r(YAML::Load("{single_laser: true, gate_chi2: 5.99, seed_single_hits: 4}"), "t.yaml");
  read(r, p);
  r.finish();
  EXPECT_TRUE(p.single_laser);
  EXPECT_DOUBLE_EQ(p.gate_chi2, 5.99);
  EXPECT_EQ(p.seed_single_hits, 4);
  EXPECT_DOUBLE_EQ(p.accel_noise_m_s2, core::tracking::TrackerParams{}.accel_noise_m_s2);
}

TEST(ConfigTracking, RejectsBadValues) {
  core::tracking::TrackerParams p;
  Reader r1(YAML::Load("{gate_chi2: -1}"), "t.yaml");
  EXPECT_THROW(read(r1, p), ConfigError);
  Reader r2(YAML::Load("{seed_window_scans: 3, seed_single_hits: 6}"), "t.yaml");
  EXPECT_THROW(read(r2, p), ConfigError);
  Reader r3(YAML::Load("{gate_chi: 3}"), "t.yaml");
  core::tracking::TrackerParams fresh;
  read(r3, fresh);
  EXPECT_THROW(r3.finish(), ConfigError);
}

TEST(ConfigVerify, DefaultsAndChoices) {
  core::verify::VerifierParams p;
  Reader r(YAML::Load("{upper_body_detector: hog, face_ratio_max: 2.5}"), "v.yaml");
  read(r, p);
  r.finish();
  EXPECT_EQ(p.upper_body_detector, "hog");
  EXPECT_DOUBLE_EQ(p.face_ratio_max, 2.5);
  EXPECT_DOUBLE_EQ(p.patch_height_m, 1.0);  // the paper's 1 m
  Reader bad(YAML::Load("{upper_body_detector: dpm}"), "v.yaml");
  EXPECT_THROW(read(bad, p), ConfigError);
  Reader inv(YAML::Load("{face_ratio_min: 2, face_ratio_max: 1}"), "v.yaml");
  EXPECT_THROW(read(inv, p), ConfigError);
}

TEST(ConfigGaze, WeightsMap) {
  core::gaze::GazeParams p;
  Reader r(YAML::Load("{weights: {angle: 2.0, discount: 0.5}, dwell_s: 2}"), "g.yaml");
  read(r, p);
  r.finish();
  EXPECT_DOUBLE_EQ(p.w_angle, 2.0);
  EXPECT_DOUBLE_EQ(p.w_discount, 0.5);
  EXPECT_DOUBLE_EQ(p.w_unviewed, core::gaze::GazeParams{}.w_unviewed);
  EXPECT_DOUBLE_EQ(p.dwell_s, 2.0);
  Reader bad(YAML::Load("{weights: {angel: 2.0}}"), "g.yaml");
  EXPECT_THROW(read(bad, p), ConfigError);
}

}  // namespace
}  // namespace att::config
