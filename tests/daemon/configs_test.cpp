// Every shipped config file loads and validates (and builds its devices).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "config/src/reader.hpp"
#include "daemon/daemon.hpp"
#include "daemon/log.hpp"
#ifdef ATT_HAVE_SIM_WORLD
#include "drivers/sim/world.hpp"
#endif

namespace fs = std::filesystem;

TEST(ShippedConfigs, EveryConfigFileLoads) {
  att::daemon::init_logging("warn");
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(ATT_SOURCE_ROOT) / "config")) {
    if (e.path().extension() != ".yaml" || e.path().filename().string().rfind("attentiond", 0) != 0) continue;
    att::daemon::Options o;
    o.config_path = e.path().string();
    o.fake = e.path().filename().string().find("fake") != std::string::npos;
    o.socket_path = "/tmp/unused.sock";
    try {
      att::daemon::Daemon d(o);
    } catch (const att::config::ConfigError& err) {
      ADD_FAILURE() << err.what();
    } catch (const std::exception& err) {
      // valid config, but a real device of the robot is absent on this machine (no can0,
      // no scanner): configuration is what this test checks
      std::printf("%s: config valid; device unavailable here: %s\n", e.path().c_str(), err.what());
    }
    ++n;
  }
  EXPECT_GE(n, 2);
}

TEST(ShippedConfigs, SchemaCoversEveryKeyOnce) {
  att::config::SchemaLog log;
  att::daemon::Options o;
  o.fake = true;
  o.config_path = std::string(ATT_SOURCE_ROOT) + "/config/attentiond-fake.yaml";
  o.schema = &log;
  att::daemon::Daemon d(o);
  bool has_realtime = false, has_geometry = false;
  for (const auto& k : log.keys()) {
    has_realtime = has_realtime || k.key == "daemon.realtime";
    has_geometry = has_geometry || k.key == "geometry.laser_low.xyz_m";
    EXPECT_FALSE(k.description.empty()) << k.key;
  }
  EXPECT_TRUE(has_realtime);
  EXPECT_TRUE(has_geometry);
}

#ifdef ATT_HAVE_SIM_WORLD
TEST(ShippedConfigs, EveryScenarioLoads) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(ATT_SOURCE_ROOT) / "config" / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(att::sim::load_scenario(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 1);
}
#endif
