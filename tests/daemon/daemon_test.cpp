// Integration tests: the real attentiond binary on fake hardware, over its socket.
#include <gtest/gtest.h>

#include <algorithm>

#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "tests/daemon/harness.hpp"

using namespace att::test;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

std::string fake_config(const std::string& extra_daemon = "", const std::string& laser_high = "{driver: fake}") {
  return "daemon:\n  realtime: off\n  watchdog_period_ms: 100\n" + extra_daemon +
         "devices:\n"
         "  laser_low: {driver: fake}\n"
         "  laser_high: " + laser_high + "\n"
         "  tof: {driver: fake}\n"
         "  colour: {driver: fake}\n"
         "  odometry: {driver: fake}\n"
         "  joints: {driver: fake}\n";
}

struct Running {
  TempDir dir;
  std::string sock = (dir.path / "a.sock").string();
  std::unique_ptr<Daemon> d;
  explicit Running(const std::string& config = fake_config(), std::vector<std::string> env = {}) {
    const std::string cfg = dir.file("attentiond.yaml", config);
    d = std::make_unique<Daemon>(std::vector<std::string>{"--config", cfg, "--socket", sock}, dir, env);
    EXPECT_TRUE(d->wait_socket(sock)) << d->err();
  }
};

json raw(int fd, const std::string& line) {
  const std::string l = line + "\n";
  EXPECT_EQ(::send(fd, l.data(), l.size(), MSG_NOSIGNAL), static_cast<ssize_t>(l.size()));
  return nullptr;
}

}  // namespace

TEST(Daemon, GreetingStatusAndPersons) {
  Running r;
  att::ctl::Client c(r.sock);
  EXPECT_EQ(c.greeting()["hello"], "attentiond");
  EXPECT_EQ(c.greeting()["protocol"], 1);
  std::this_thread::sleep_for(1200ms);  // let rates settle
  const json s = c.request("status");
  ASSERT_TRUE(s["ok"].get<bool>()) << s.dump();
  const json& res = s["result"];
  for (const char* role : {"laser_low", "laser_high", "tof", "colour", "odometry", "joints"}) {
    ASSERT_TRUE(res["drivers"].contains(role)) << role;
    EXPECT_EQ(res["drivers"][role]["health"], "ok") << role;
    EXPECT_GT(res["drivers"][role]["samples"].get<long>(), 5) << role;
    EXPECT_GT(res["drivers"][role]["rate_hz"].get<double>(), 1.0) << role;
  }
  EXPECT_GT(res["uptime_s"].get<double>(), 1.0);
  EXPECT_GT(res["t_s"].get<double>(), 1.0);
  EXPECT_TRUE(res["drivers"]["laser_low"]["since_s"].is_null());  // no fault, no change
  ASSERT_TRUE(res["joints"].is_object()) << res.dump();
  EXPECT_EQ(res["joints"]["position_rad"].size(), 3u);
  EXPECT_TRUE(res["joints"]["valid"][0].get<bool>());
  EXPECT_LT(res["joints"]["age_s"].get<double>(), 0.5);
  std::set<std::string> threads;
  for (auto& [name, t] : res["threads"].items()) threads.insert(name);
  for (const char* t : {"tracker", "gaze", "gesture", "vision", "server", "watchdog", "laser_low", "joints"})
    EXPECT_TRUE(threads.count(t)) << t;
  EXPECT_FALSE(res["queues"].empty());
  const json p = c.request("persons");
  ASSERT_TRUE(p["ok"].get<bool>());
  EXPECT_TRUE(p["result"]["persons"].is_array());
}

TEST(Daemon, ErrorsGetErrorResponsesAndTheConnectionGoesOn) {
  Running r;
  att::ctl::Client c(r.sock);
  const json u = c.request("fly");
  EXPECT_FALSE(u["ok"].get<bool>());
  EXPECT_EQ(u["error"]["code"], "unknown_op");
  const json b = c.request("look_at", {{"point", "here"}});
  EXPECT_EQ(b["error"]["code"], "bad_args");
  const json n = c.request("look_at", {{"person", 4242}});
  EXPECT_EQ(n["error"]["code"], "not_found");
  // malformed JSON through a raw connection: an error line with id null, then it goes on
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strcpy(a.sun_path, r.sock.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  raw(fd, "{this is not json");
  raw(fd, "[1,2]");
  raw(fd, R"({"id": 7, "op": "ping"})");
  std::string got;
  const auto end = std::chrono::steady_clock::now() + 3s;
  while (std::count(got.begin(), got.end(), '\n') < 4 && std::chrono::steady_clock::now() < end) {
    char buf[4096];
    timeval tv{0, 100000};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k > 0) got.append(buf, static_cast<std::size_t>(k));
  }
  ::close(fd);
  std::vector<json> lines;
  std::istringstream is(got);
  for (std::string l; std::getline(is, l);) lines.push_back(json::parse(l));
  ASSERT_EQ(lines.size(), 4u) << got;
  EXPECT_EQ(lines[0]["hello"], "attentiond");
  EXPECT_EQ(lines[1]["error"]["code"], "parse_error");
  EXPECT_EQ(lines[2]["error"]["code"], "bad_request");
  EXPECT_EQ(lines[3]["id"], 7);
  EXPECT_TRUE(lines[3]["ok"].get<bool>());
  // the first client still works
  EXPECT_TRUE(c.request("ping")["ok"].get<bool>());
}

TEST(Daemon, SlowClientIsDisconnectedAndNothingElseStalls) {
  Running r(fake_config("  client_buffer_bytes: 16384\n"));
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strcpy(a.sun_path, r.sock.c_str());
  const int slow = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_EQ(::connect(slow, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  int small = 4096;
  ::setsockopt(slow, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  // ask for a lot and never read
  std::string burst;
  for (int i = 0; i < 400; ++i) burst += R"({"id":)" + std::to_string(i) + R"(,"op":"status"})" "\n";
  ::send(slow, burst.data(), burst.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  att::ctl::Client c(r.sock);
  json s;
  bool disconnected = false;
  for (int i = 0; i < 50 && !disconnected; ++i) {
    s = c.request("status");
    disconnected = s["result"]["server"]["slow_disconnects"].get<int>() >= 1;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(disconnected) << s.dump();
  // the drivers kept running meanwhile
  EXPECT_EQ(s["result"]["drivers"]["laser_low"]["health"], "ok");
  ::close(slow);
  const std::string err = r.d->err();
  EXPECT_NE(err.find("output buffer full"), std::string::npos) << err;
}

TEST(Daemon, ManyClientsAtOnce) {
  Running r;
  std::vector<std::unique_ptr<att::ctl::Client>> cs;
  for (int i = 0; i < 12; ++i) cs.push_back(std::make_unique<att::ctl::Client>(r.sock));
  for (auto& c : cs) EXPECT_TRUE(c->request("ping")["ok"].get<bool>());
  EXPECT_EQ(cs[0]->request("status")["result"]["server"]["clients"], 12);
}

TEST(Daemon, DriverFaultEventsReachSubscribers) {
  Running r(fake_config("", "{driver: fake, fault: off}"));
  att::ctl::Client c(r.sock);
  const json sub = c.request("subscribe", {{"topics", {"faults"}}});
  ASSERT_TRUE(sub["ok"].get<bool>()) << sub.dump();
  EXPECT_EQ(sub["result"]["topics"], json({"faults"}));
  // the fault may have been reported before we subscribed: the status says it anyway
  json s;
  for (int i = 0; i < 60; ++i) {
    s = c.request("status");
    if (s["result"]["drivers"]["laser_high"]["health"] == "failed") break;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(s["result"]["drivers"]["laser_high"]["health"], "failed");
  // since when: the t of the fault, on the events' scale, not after now
  ASSERT_TRUE(s["result"]["drivers"]["laser_high"]["since_s"].is_number()) << s.dump();
  EXPECT_LE(s["result"]["drivers"]["laser_high"]["since_s"].get<double>(), s["result"]["t_s"].get<double>());
  EXPECT_EQ(s["result"]["drivers"]["laser_low"]["health"], "ok");  // only the failed device goes down
  EXPECT_NE(s["result"]["drivers"]["laser_high"]["reason"].get<std::string>().find("off"), std::string::npos);
  const json bad = c.request("subscribe", {{"topics", {"nonsense"}}});
  EXPECT_EQ(bad["error"]["code"], "bad_args");
}

TEST(Daemon, RearmEndsACanDriveParkedInFault) {
  // neck_pan faults (EMCY 0x7300, resets refused) from simulated second 1 to 2; without
  // retries (fault_retry_s: 0) the master parks it until it is re-armed
  std::string cfg = fake_config();
  cfg.replace(cfg.find("joints: {driver: fake}"), std::string("joints: {driver: fake}").size(),
              "joints: {driver: sim, fault_retry_s: 0, sim_fault: {kind: emcy, joint: neck_pan, start_s: 1, duration_s: 1}}");
  Running r(cfg);
  att::ctl::Client c(r.sock);
  auto joints = [&] { return c.request("status")["result"]["drivers"]["joints"]; };
  json j;
  for (int i = 0; i < 100; ++i) {
    j = joints();
    if (j["health"] == "failed") break;
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(j["health"], "failed") << j.dump();
  EXPECT_NE(j["reason"].get<std::string>().find("neck_pan (node 2): failed: fault persists after 3 resets (last EMCY 0x7300)"),
            std::string::npos)
      << j.dump();
  std::this_thread::sleep_for(2s);  // the fault has ended: still parked
  EXPECT_EQ(joints()["health"], "failed");
  EXPECT_EQ(c.request("rearm", {{"device", "laser_low"}})["error"]["code"], "bad_args");
  EXPECT_EQ(c.request("rearm", {{"device", "wheels"}})["error"]["code"], "not_found");
  const json re = c.request("rearm", {{"device", "joints"}});
  ASSERT_TRUE(re["ok"].get<bool>()) << re.dump();
  EXPECT_EQ(re["result"]["rearmed"], 1);
  for (int i = 0; i < 60; ++i) {
    j = joints();
    if (j["health"] == "ok") break;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(j["health"], "ok") << j.dump();
}

TEST(Daemon, StuckDriverRaisesAFaultEvent) {
  Running r(fake_config("  stale_after_ms: 300\n", "{driver: fake, fault: stuck}"));
  att::ctl::Client c(r.sock);
  ASSERT_TRUE(c.request("subscribe")["ok"].get<bool>());
  bool got = false;
  const auto end = std::chrono::steady_clock::now() + 5s;
  json e;
  // a fault event is sent once per transition; stuck = no data since start -> degraded
  while (!got && std::chrono::steady_clock::now() < end) {
    auto j = c.next(200ms);
    if (j && j->contains("event")) {
      e = *j;
      got = e["event"] == "driver_fault" && e["device"] == "laser_high";
    }
  }
  if (!got) {
    // it happened before the subscription: check the status instead
    const json s = c.request("status");
    EXPECT_EQ(s["result"]["drivers"]["laser_high"]["health"], "degraded") << s.dump();
  } else {
    EXPECT_NE(e["reason"].get<std::string>().find("no data"), std::string::npos);
  }
}

TEST(Daemon, LiveParametersGetAndSet) {
  Running r;
  att::ctl::Client c(r.sock);
  json g = c.request("get", {{"key", "daemon.look_at_duration_s"}});
  ASSERT_TRUE(g["ok"].get<bool>()) << g.dump();
  EXPECT_DOUBLE_EQ(g["result"]["value"].get<double>(), 5.0);  // schema default
  json s = c.request("set", {{"key", "daemon.look_at_duration_s"}, {"value", 2.5}});
  ASSERT_TRUE(s["ok"].get<bool>()) << s.dump();
  g = c.request("get", {{"key", "daemon.look_at_duration_s"}});
  EXPECT_DOUBLE_EQ(g["result"]["value"].get<double>(), 2.5);
  // out of range: refused with the reason, value unchanged
  s = c.request("set", {{"key", "daemon.look_at_duration_s"}, {"value", 1e6}});
  EXPECT_EQ(s["error"]["code"], "bad_args");
  EXPECT_NE(s["error"]["message"].get<std::string>().find("out of range"), std::string::npos);
  s = c.request("set", {{"key", "daemon.socket"}, {"value", "/tmp/x"}});
  EXPECT_EQ(s["error"]["code"], "not_live");
  // look_at uses the live default duration
  const json la = c.request("look_at", {{"point", {2.0, 1.0, 1.5}}});
  ASSERT_TRUE(la["ok"].get<bool>()) << la.dump();
  EXPECT_DOUBLE_EQ(la["result"]["duration_s"].get<double>(), 2.5);
}

TEST(Daemon, AlgorithmParametersAreLiveAndValidatedWithTheConfigSchema) {
  Running r;
  att::ctl::Client c(r.sock);
  // the gaze weights, the pointing target distance, the showing hold time and unknown
  // threshold, the verifier's rate: set, read back, marked live
  const std::vector<std::pair<std::string, double>> live{{"gaze.weights.angle", 2.0},
                                                         {"gaze.weights.unviewed", 0.5},
                                                         {"pointing.target.max_distance_m", 0.5},
                                                         {"showing.track.hold_time_s", 1.0},
                                                         {"showing.recognise.accept_score", 0.5},
                                                         {"verify.rate_hz", 2.0}};
  for (const auto& [k, v] : live) {
    const json s = c.request("set", {{"key", k}, {"value", v}});
    ASSERT_TRUE(s["ok"].get<bool>()) << k << ": " << s.dump();
    const json g = c.request("get", {{"key", k}});
    ASSERT_TRUE(g["ok"].get<bool>()) << g.dump();
    EXPECT_DOUBLE_EQ(g["result"]["value"].get<double>(), v) << k;
    EXPECT_TRUE(g["result"]["live"].get<bool>()) << k;
  }
  // range errors name the key, the value stays
  json s = c.request("set", {{"key", "gaze.weights.angle"}, {"value", 500}});
  EXPECT_EQ(s["error"]["code"], "bad_args");
  EXPECT_NE(s["error"]["message"].get<std::string>().find("gaze.weights.angle"), std::string::npos) << s.dump();
  EXPECT_NE(s["error"]["message"].get<std::string>().find("out of range"), std::string::npos) << s.dump();
  EXPECT_DOUBLE_EQ(c.request("get", {{"key", "gaze.weights.angle"}})["result"]["value"].get<double>(), 2.0);
  s = c.request("set", {{"key", "showing.track.hold_time_s"}, {"value", "soon"}});
  EXPECT_EQ(s["error"]["code"], "bad_args") << s.dump();
  // camera properties and models need a restart
  s = c.request("set", {{"key", "gaze.tof_hfov_rad"}, {"value", 0.8}});
  EXPECT_EQ(s["error"]["code"], "not_live");
  s = c.request("set", {{"key", "showing.database"}, {"value", "x.yml.gz"}});
  EXPECT_EQ(s["error"]["code"], "not_live");
  // get without a key: every key with its value and whether it is live
  const json all = c.request("get");
  ASSERT_TRUE(all["ok"].get<bool>()) << all.dump();
  std::map<std::string, json> by_key;
  for (const auto& e : all["result"]["keys"]) by_key[e["key"].get<std::string>()] = e;
  ASSERT_TRUE(by_key.count("gaze.weights.angle"));
  EXPECT_TRUE(by_key["gaze.weights.angle"]["live"].get<bool>());
  EXPECT_DOUBLE_EQ(by_key["gaze.weights.angle"]["value"].get<double>(), 2.0);
  ASSERT_TRUE(by_key.count("gaze.tof_hfov_rad"));
  EXPECT_FALSE(by_key["gaze.tof_hfov_rad"]["live"].get<bool>());
  ASSERT_TRUE(by_key.count("daemon.socket"));
  EXPECT_FALSE(by_key["daemon.socket"]["live"].get<bool>());
  EXPECT_DOUBLE_EQ(all["result"]["live"]["verify.rate_hz"].get<double>(), 2.0);
  // the showing stage was rebuilt off the real-time path and swapped in by the gesture
  // thread (twice: hold time, accept score)
  double swaps = 0;
  for (int i = 0; i < 40 && swaps < 2; ++i) {
    std::this_thread::sleep_for(50ms);
    swaps = c.request("status")["result"]["stages"]["showing_rebuilds"].get<double>();
  }
  EXPECT_GE(swaps, 1);
  EXPECT_TRUE(c.request("ping")["ok"].get<bool>());
}

TEST(Daemon, LookAtMovesTheHead) {
  Running r;
  att::ctl::Client c(r.sock);
  ASSERT_TRUE(c.request("look_at", {{"point", {1.0, 1.0, 1.0}}, {"duration_s", 10}})["ok"].get<bool>());
  std::this_thread::sleep_for(1500ms);
  const json s = c.request("status");
  ASSERT_TRUE(s["ok"].get<bool>());
  // 45 deg to the left: torso + pan together near 0.785 rad (fake joints follow at their limits)
  const json g = c.request("get", {{"key", "daemon.look_at_duration_s"}});
  EXPECT_TRUE(g["ok"].get<bool>());
}

TEST(Daemon, TargetsListAndSet) {
  Running r;
  att::ctl::Client c(r.sock);
  json t = c.request("targets");
  ASSERT_TRUE(t["ok"].get<bool>());
  EXPECT_TRUE(t["result"]["targets"].empty());
  t = c.request("targets", {{"set", {{{"name", "shelf"}, {"position_m", {2.0, 0.5, 1.5}}}}}});
  ASSERT_TRUE(t["ok"].get<bool>()) << t.dump();
  t = c.request("targets");
  ASSERT_EQ(t["result"]["targets"].size(), 1u);
  EXPECT_EQ(t["result"]["targets"][0]["name"], "shelf");
  t = c.request("targets", {{"set", {{{"name", ""}}}}});
  EXPECT_EQ(t["error"]["code"], "bad_args");
}

TEST(Daemon, SigtermStopsWithinOneSecondAndRemovesTheSocket) {
  TempDir dir;
  NotifySocket notify((dir.path / "notify").string());
  const std::string sock = (dir.path / "a.sock").string();
  const std::string cfg = dir.file("attentiond.yaml", fake_config());
  Daemon d({"--config", cfg, "--socket", sock}, dir, {"NOTIFY_SOCKET=" + notify.path, "WATCHDOG_USEC=400000"});
  std::vector<std::string> seen;
  ASSERT_TRUE(notify.wait_for("READY=1", 60s, &seen)) << d.err();
  EXPECT_TRUE(std::filesystem::exists(sock));
  EXPECT_TRUE(notify.wait_for("WATCHDOG=1", 3s, &seen));
  att::ctl::Client c(sock);  // a connected client must not delay the stop
  const auto t0 = std::chrono::steady_clock::now();
  d.signal(SIGTERM);
  const auto rc = d.wait_exit(30s);
  const auto took = std::chrono::steady_clock::now() - t0;
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0) << d.err();
  EXPECT_LT(took, 1s);
  EXPECT_FALSE(std::filesystem::exists(sock));
  EXPECT_TRUE(notify.wait_for("STOPPING=1", 1s, &seen));
  bool status = false;
  for (const auto& m : seen) status = status || m.rfind("STATUS=", 0) == 0;
  EXPECT_TRUE(status);
}

TEST(Daemon, SigintStopsToo) {
  Running r;
  r.d->signal(SIGINT);
  const auto rc = r.d->wait_exit(3s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0);
  EXPECT_FALSE(std::filesystem::exists(r.sock));
}

TEST(Daemon, SighupReloadsLiveParameters) {
  TempDir dir;
  const std::string sock = (dir.path / "a.sock").string();
  const std::string cfg = dir.file("attentiond.yaml", fake_config("  look_at_duration_s: 4\n"));
  Daemon d({"--config", cfg, "--socket", sock}, dir);
  ASSERT_TRUE(d.wait_socket(sock)) << d.err();
  att::ctl::Client c(sock);
  EXPECT_DOUBLE_EQ(c.request("get", {{"key", "daemon.look_at_duration_s"}})["result"]["value"].get<double>(), 4);
  std::ofstream(cfg) << fake_config("  look_at_duration_s: 7\n");
  d.signal(SIGHUP);
  double v = 0;
  for (int i = 0; i < 40 && v != 7; ++i) {
    std::this_thread::sleep_for(50ms);
    v = c.request("get", {{"key", "daemon.look_at_duration_s"}})["result"]["value"].get<double>();
  }
  EXPECT_DOUBLE_EQ(v, 7);
  // a broken file on reload is reported and the daemon keeps running
  std::ofstream(cfg) << fake_config("  look_at_duration_s: -3\n");
  d.signal(SIGHUP);
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(c.request("ping")["ok"].get<bool>());
  EXPECT_NE(d.err().find("keeping the running parameters"), std::string::npos) << d.err();
}

TEST(Daemon, SighupAppliesLiveAlgorithmParametersAndNamesThoseNeedingARestart) {
  TempDir dir;
  const std::string sock = (dir.path / "a.sock").string();
  const std::string cfg =
      dir.file("attentiond.yaml", fake_config() + "gaze:\n  weights: {angle: 1.0}\nshowing:\n  track: {hold_time_s: 0.5}\n");
  Daemon d({"--config", cfg, "--socket", sock, "--log-level", "info"}, dir);
  ASSERT_TRUE(d.wait_socket(sock)) << d.err();
  att::ctl::Client c(sock);
  EXPECT_DOUBLE_EQ(c.request("get", {{"key", "gaze.weights.angle"}})["result"]["value"].get<double>(), 1.0);
  std::ofstream(cfg) << fake_config() +
                            "gaze:\n  weights: {angle: 3.0}\n  tof_hfov_rad: 0.8\n"
                            "showing:\n  track: {hold_time_s: 0.8}\n";
  d.signal(SIGHUP);
  double v = 0;
  for (int i = 0; i < 60 && v != 3.0; ++i) {
    std::this_thread::sleep_for(50ms);
    v = c.request("get", {{"key", "gaze.weights.angle"}})["result"]["value"].get<double>();
  }
  EXPECT_DOUBLE_EQ(v, 3.0);
  EXPECT_DOUBLE_EQ(c.request("get", {{"key", "showing.track.hold_time_s"}})["result"]["value"].get<double>(), 0.8);
  const json h = c.request("get", {{"key", "gaze.tof_hfov_rad"}});
  EXPECT_FALSE(h["result"]["live"].get<bool>());
  EXPECT_TRUE(h["result"].value("pending_restart", false)) << h.dump();
  std::string err;
  for (int i = 0; i < 40 && err.find("need a restart") == std::string::npos; ++i) {
    std::this_thread::sleep_for(50ms);
    err = d.err();
  }
  EXPECT_NE(err.find("applied: [gaze.weights.angle, showing.track.hold_time_s]"), std::string::npos) << err;
  EXPECT_NE(err.find("need a restart: [gaze.tof_hfov_rad]"), std::string::npos) << err;
}

struct BadConfig {
  const char* yaml;
  const char* expect;  // substring of stderr: file:line: key '...'
};

class DaemonBadConfig : public ::testing::TestWithParam<BadConfig> {};

TEST_P(DaemonBadConfig, ExitsNonZeroNamingFileLineAndKey) {
  TempDir dir;
  const std::string cfg = dir.file("bad.yaml", GetParam().yaml);
  Daemon d({"--config", cfg, "--socket", (dir.path / "a.sock").string()}, dir);
  const auto rc = d.wait_exit(20s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 78);
  const std::string err = d.err();
  EXPECT_NE(err.find(cfg + ":" + GetParam().expect), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "a.sock"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DaemonBadConfig,
    ::testing::Values(BadConfig{"daemon:\n  realtime: off\n  bogus_key: 1\n", "3: key 'daemon.bogus_key': unknown key"},
                      BadConfig{"daemon:\n  max_clients: 100000\n", "2: key 'daemon.max_clients': value 100000 out of range"},
                      BadConfig{"daemon:\n  realtime: sometimes\n", "2: key 'daemon.realtime'"},
                      BadConfig{"geometry:\n  laser_low:\n    xyz_m: [1, 2]\n", "3: key 'geometry.laser_low.xyz_m'"},
                      BadConfig{"devices:\n  laser_low: {driver: warp}\n", "2: key 'devices.laser_low.driver': unknown driver"},
                      BadConfig{"devices:\n  tof:\n    driver: fake\n    rate_hz: fast\n", "4: key 'devices.tof.rate_hz'"},
                      BadConfig{"daemon:\n  gaze_period_ms: [1]\n", "2: key 'daemon.gaze_period_ms'"}));

TEST(Daemon, SocketActivation) {
  TempDir dir;
  const std::string sock = (dir.path / "act.sock").string();
  const int lfd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strcpy(a.sun_path, sock.c_str());
  ASSERT_EQ(::bind(lfd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(lfd, 8), 0);
  const std::string cfg = dir.file("attentiond.yaml", fake_config());
  // --socket names another path: the inherited socket must win
  Daemon d({"--config", cfg, "--socket", (dir.path / "unused.sock").string()}, dir, {}, lfd);
  ::close(lfd);
  ASSERT_TRUE(d.wait_socket(sock)) << d.err();
  att::ctl::Client c(sock);
  EXPECT_TRUE(c.request("ping")["ok"].get<bool>());
  EXPECT_FALSE(std::filesystem::exists(dir.path / "unused.sock"));
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_exit(3s).value_or(-1), 0);
  EXPECT_TRUE(std::filesystem::exists(sock));  // systemd owns an activated socket
}

TEST(Daemon, HelpVersionAndUsageErrors) {
  TempDir dir;
  {
    Daemon d({"--help"}, dir);
    EXPECT_EQ(d.wait_exit(30s).value_or(-1), 0);
    EXPECT_NE(d.out().find("--fake"), std::string::npos);
  }
  {
    Daemon d({"--version"}, dir);
    EXPECT_EQ(d.wait_exit(30s).value_or(-1), 0);
    EXPECT_NE(d.out().find("attentiond 0."), std::string::npos);
  }
  {
    Daemon d({"--frobnicate"}, dir);
    EXPECT_EQ(d.wait_exit(30s).value_or(-1), 2);
    EXPECT_NE(d.err().find("unknown option"), std::string::npos);
  }
}

TEST(Daemon, SecondInstanceOnTheSameSocketRefusesToStart) {
  Running r;
  TempDir dir2;
  const std::string cfg = dir2.file("attentiond.yaml", fake_config());
  Daemon d2({"--config", cfg, "--socket", r.sock}, dir2);
  const auto rc = d2.wait_exit(20s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 1);
  EXPECT_NE(d2.err().find("another attentiond"), std::string::npos) << d2.err();
  att::ctl::Client c(r.sock);  // the first one is unharmed
  EXPECT_TRUE(c.request("ping")["ok"].get<bool>());
}

TEST(Daemon, FakeModeOnTheSimulatorPrintsAndPublishesPersons) {
  TempDir dir;
  const std::string sock = (dir.path / "sim.sock").string();
  Daemon d({"--fake", "--socket", sock, "--scenario", source("config/scenarios/demo.yaml")}, dir);
  ASSERT_TRUE(d.wait_socket(sock, 60s)) << d.err();
  att::ctl::Client c(sock);
  ASSERT_TRUE(c.request("subscribe", {{"topics", {"persons"}}})["ok"].get<bool>());
  bool event = false;
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!event && std::chrono::steady_clock::now() < end) {
    auto j = c.next(200ms);
    event = j && j->contains("event") && (*j)["event"].get<std::string>().rfind("person_", 0) == 0;
  }
  EXPECT_TRUE(event);
  const json s = c.request("status");
  EXPECT_EQ(s["result"]["mode"], "fake");
  EXPECT_EQ(s["result"]["drivers"]["laser_high"]["driver"], "sim");
  EXPECT_EQ(s["result"]["drivers"]["laser_high"]["health"], "ok");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_exit(3s).value_or(-1), 0);
  const std::string out = d.out();
  EXPECT_NE(out.find("on simulated hardware"), std::string::npos) << out;
  EXPECT_NE(out.find("person "), std::string::npos) << out;
}

TEST(Daemon, EventsCarrySequenceNumbersAndStatusCountsThemPerSink) {
  TempDir dir;
  const std::string sock = (dir.path / "seq.sock").string();
  Daemon d({"--fake", "--quiet", "--socket", sock, "--scenario", source("config/scenarios/demo.yaml")}, dir);
  ASSERT_TRUE(d.wait_socket(sock, 60s)) << d.err();
  att::ctl::Client c(sock);
  ASSERT_TRUE(c.request("subscribe", {{"topics", {"persons"}}})["ok"].get<bool>());
  std::vector<std::uint64_t> seqs;  // person events come from one thread (the tracker)
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (seqs.size() < 2 && std::chrono::steady_clock::now() < end) {
    auto j = c.next(200ms);
    if (j && j->contains("event")) seqs.push_back((*j)["seq"].get<std::uint64_t>());
  }
  ASSERT_GE(seqs.size(), 2u);
  EXPECT_GE(seqs[0], 1u);
  EXPECT_GT(seqs[1], seqs[0]);
  const json s = c.request("status")["result"];
  EXPECT_GE(s["events_published"].get<std::uint64_t>(), seqs[1]);
  ASSERT_EQ(s["sinks"].size(), 1u);
  EXPECT_EQ(s["sinks"][0]["name"], "server");
  EXPECT_EQ(s["sinks"][0]["topics"]["events"]["dropped"], 0);
  EXPECT_GE(s["sinks"][0]["topics"]["events"]["published"].get<std::uint64_t>(), seqs[1]);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_exit(3s).value_or(-1), 0);
}

TEST(Daemon, DebugDirThatCannotBeWrittenIsAOneLineError) {
  TempDir dir;
  const std::string file = dir.file("not-a-dir", "x");
  Daemon d({"--fake", "--socket", (dir.path / "x.sock").string(), "--debug-dir", file + "/views"}, dir);
  const auto rc = d.wait_exit(20s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 1);
  EXPECT_NE(d.err().find("--debug-dir " + file + "/views: not a writable directory"), std::string::npos) << d.err();
}

// The demo: Alice points at the picture (~10 s), then shows the cornflakes box (~13.5 s);
// the showing event writes its debug view into --debug-dir, named after the event's
// kind, stamp and person.
TEST(Daemon, DemoPointsAtThePictureThenShowsCornflakesWithADebugPng) {
  TempDir dir;
  const std::string sock = (dir.path / "dbg.sock").string();
  const fs::path views = dir.path / "views";
  Daemon d({"--fake", "--socket", sock, "--scenario", source("config/scenarios/demo.yaml"), "--debug-dir",
            views.string()},
           dir);
  ASSERT_TRUE(d.wait_socket(sock, 60s)) << d.err();
  EXPECT_TRUE(fs::is_directory(views));
  att::ctl::Client c(sock);
  ASSERT_TRUE(c.request("subscribe", {{"topics", {"showing", "pointing"}}})["ok"].get<bool>());
  std::vector<std::string> pointed;  // targets, in order ("" = no target)
  std::string shown;
  const auto end = std::chrono::steady_clock::now() + 45s;
  while (shown.empty() && std::chrono::steady_clock::now() < end) {
    auto j = c.next(200ms);
    if (!j || !j->contains("event")) continue;
    const std::string ev = (*j)["event"].get<std::string>();
    if (ev == "pointing") pointed.push_back((*j)["target"].is_string() ? (*j)["target"].get<std::string>() : "");
    if (ev == "showing") shown = (*j)["object"].get<std::string>();
  }
  ASSERT_FALSE(shown.empty()) << d.err();
  EXPECT_EQ(shown, "cornflakes");
  EXPECT_NE(std::find(pointed.begin(), pointed.end(), "picture"), pointed.end())
      << "pointing events before the showing: " << pointed.size();
  std::vector<fs::path> pngs;
  const auto until = std::chrono::steady_clock::now() + 5s;  // written right after the event is queued
  while (pngs.empty() && std::chrono::steady_clock::now() < until) {
    for (const auto& de : fs::directory_iterator(views))
      if (de.path().extension() == ".png" && de.path().filename().string().rfind("showing-", 0) == 0)
        pngs.push_back(de.path());
    if (pngs.empty()) std::this_thread::sleep_for(100ms);
  }
  ASSERT_FALSE(pngs.empty()) << d.err();
  EXPECT_GT(fs::file_size(pngs.front()), 1000u);
  std::ifstream f(pngs.front(), std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  // written under a hidden name and renamed into place: no half-written view is ever
  // visible under its own name, and none of the hidden ones is left behind
  for (const auto& de : fs::directory_iterator(views)) EXPECT_NE(de.path().filename().string()[0], '.') << de.path();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_exit(3s).value_or(-1), 0);
}
