// The record sink (daemon/sinks/record.hpp) in a running daemon on simulated hardware:
// --record writes every sensor input, tracks and events, and the file holds exactly the
// counts the daemon reports; the socket ops record_start / record_stop; a full disk
// (/dev/full) and a size limit stop the recording with a fault event and a "failed"
// state while the daemon keeps running; bad op arguments are clear errors.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <fstream>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "daemon/daemon.hpp"
#include "daemon/log.hpp"
#include "daemon/sinks/sink.hpp"
#include "drivers/mcap/mcap.hpp"
#include "drivers/ros2msg/messages.hpp"

namespace {

using namespace att::daemon;
using json = nlohmann::json;
namespace fs = std::filesystem;

// Asks the socket's operations through the request channel and watches the events.
class Probe : public Sink {
 public:
  const char* name() const override { return "ros2"; }  // a free row of the thread table
  Topics consumes() const override { return topics({Topic::kEvents}); }
  void attach(SinkPort& port, const SinkContext& ctx) override {
    port_ = &port;
    ctx_ = ctx;
  }
  void run(const std::atomic<bool>& stop, LoopStats& ls) override {
    while (!stop.load()) {
      ls.beat(att::hal::Clock::now());
      port_->bell().wait(std::chrono::milliseconds(50));
      std::lock_guard<std::mutex> l(mu_);
      port_->drain_events([this](const Event& e) { events_.push_back(to_json(e, ctx_.origin)); });
    }
  }
  json ask(const json& req) {
    std::mutex m;
    std::condition_variable cv;
    std::string reply;
    EXPECT_TRUE(ctx_.requests->submit(req.dump(), [&](std::string r) {
      std::lock_guard<std::mutex> l(m);
      reply = std::move(r);
      cv.notify_all();
    }));
    std::unique_lock<std::mutex> l(m);
    EXPECT_TRUE(cv.wait_for(l, std::chrono::seconds(10), [&] { return !reply.empty(); }));
    return reply.empty() ? json() : json::parse(reply);
  }
  std::vector<json> events() {
    std::lock_guard<std::mutex> l(mu_);
    return events_;
  }

 private:
  SinkPort* port_ = nullptr;
  SinkContext ctx_;
  std::mutex mu_;
  std::vector<json> events_;
};

struct Daemon1 {
  Probe* probe = nullptr;
  std::unique_ptr<Daemon> d;
  explicit Daemon1(Options o) {
    init_logging("warn");
    o.fake = true;
    o.print_events = 0;
    o.socket_path = "/tmp/att-record-test-" + std::to_string(::getpid()) + ".sock";
    o.extra_sinks.push_back([this]() -> std::unique_ptr<Sink> {
      auto p = std::make_unique<Probe>();
      probe = p.get();
      return p;
    });
    d = std::make_unique<Daemon>(o);
    d->start();
  }
  ~Daemon1() { d->stop(); }
  json record_state() {
    const json s = probe->ask({{"id", 1}, {"op", "status"}});
    for (const auto& k : s["result"]["sinks"])
      if (k["name"] == "record") return k;
    return {};
  }
};

std::string temp(const std::string& name) {
  return (fs::path(::testing::TempDir()) / ("record_test_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::map<std::string, std::uint64_t> count_file(const std::string& path, att::mcap::ScanResult& scan,
                                                std::map<std::string, std::string>& types) {
  att::mcap::Reader r(path);
  std::map<std::string, std::uint64_t> n;
  scan = r.read_messages([&](const att::mcap::Message& m) { ++n[m.channel->topic]; });
  for (const auto& [id, c] : r.channels()) types[c.topic] = r.schemas().at(c.schema_id).name;
  return n;
}

}  // namespace

TEST(Record, RecordsEverySensorTracksAndEventsAndTheFileHoldsWhatTheDaemonSays) {
  const std::string path = temp("run.mcap");
  Options o;
  o.record_path = path;
  json stopped;
  {
    Daemon1 run(o);
    std::this_thread::sleep_for(std::chrono::seconds(6));
    const json st = run.record_state();
    ASSERT_FALSE(st.is_null());
    EXPECT_EQ(st["state"]["state"], "recording") << st.dump();
    EXPECT_EQ(st["consumes"].size(), 8u) << st.dump();
    const json twice = run.probe->ask({{"id", 1}, {"op", "record_start"}, {"path", temp("second.mcap")}});
    ASSERT_TRUE(twice.contains("error")) << twice.dump();
    EXPECT_EQ(twice["error"]["code"], "busy") << twice.dump();
    EXPECT_FALSE(fs::exists(temp("second.mcap")));
    stopped = run.probe->ask({{"id", 2}, {"op", "record_stop"}});
    ASSERT_TRUE(stopped["ok"].get<bool>()) << stopped.dump();
    const json again = run.probe->ask({{"id", 3}, {"op", "record_stop"}});
    EXPECT_EQ(again["error"]["code"], "not_recording") << again.dump();
    const json st2 = run.record_state();
    EXPECT_EQ(st2["state"]["state"], "idle") << st2.dump();
    EXPECT_EQ(st2["state"]["last"]["state"], "closed") << st2.dump();
  }
  const json& res = stopped["result"];
  EXPECT_EQ(res["state"], "closed");
  EXPECT_EQ(res["lost"], 0);
  att::mcap::ScanResult scan;
  std::map<std::string, std::string> types;
  const auto n = count_file(path, scan, types);
  EXPECT_TRUE(scan.complete) << scan.reason;
  EXPECT_EQ(res["messages"].get<std::uint64_t>(), scan.messages);
  for (const auto& [topic, count] : res["channels"].items()) EXPECT_EQ(n.at(topic), count.get<std::uint64_t>()) << topic;
  // every sensor, near its rate (6 s at 40, 40, 30, 30, 50, 100 Hz; at least a third of it
  // on a loaded machine), tracks and the appearing person's event
  for (const char* t : {"/scan_low", "/scan_high", "/tof/points", "/camera/image_raw", "/odom", "/joint_states"})
    EXPECT_GT(n.count(t) ? n.at(t) : 0, 50u) << t;
  EXPECT_GT(n.at("/joint_states"), n.at("/scan_low"));
  EXPECT_GT(n.at("/attentiond/tracks"), 20u);
  EXPECT_EQ(types["/scan_low"], "sensor_msgs/msg/LaserScan");
  EXPECT_EQ(types["/tof/points"], "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(types["/camera/image_raw"], "sensor_msgs/msg/Image");
  EXPECT_EQ(types["/odom"], "nav_msgs/msg/Odometry");
  EXPECT_EQ(types["/joint_states"], "sensor_msgs/msg/JointState");
  // the daemon's status once a second as diagnostic_msgs/DiagnosticArray, one status per device
  EXPECT_EQ(types["/diagnostics"], "diagnostic_msgs/msg/DiagnosticArray");
  EXPECT_GE(n.count("/diagnostics") ? n.at("/diagnostics") : 0, 3u);
  {
    att::mcap::Reader dr(path);
    std::size_t full = 0, msgs = 0;
    dr.read_messages([&](const att::mcap::Message& m) {
      if (m.channel->topic != "/diagnostics") return;
      att::ros2msg::DiagnosticArray a;
      att::ros2msg::decode(m.data.data(), m.data.size(), a);
      ++msgs;
      std::set<std::string> names;
      for (const auto& x : a.status) names.insert(x.name);
      if (names.count("attentiond: laser_low") && names.count("attentiond: joints") && a.status.size() == 6) ++full;
    });
    EXPECT_EQ(full, msgs) << "every /diagnostics message has the six devices";
  }
  // the config and the rosbag2 record
  att::mcap::Reader r(path);
  r.read_messages([](const att::mcap::Message&) {});
  bool config = false, bag = false;
  for (const auto& m : r.metadata()) {
    if (m.name == "attentiond.config") {
      config = m.metadata.at("config_yaml").find("devices:") != std::string::npos && m.metadata.at("mode") == "fake";
    }
    if (m.name == "rosbag2") {
      // rosbag2 (Iron and later) reads ROS_DISTRO from this record
      EXPECT_EQ(m.metadata.count("ROS_DISTRO") ? m.metadata.at("ROS_DISTRO") : "", "humble");
      // the bag's metadata as rosbag2 writes metadata.yaml: every field its reader requires of version 5
      const YAML::Node y = YAML::Load(m.metadata.at("serialized_bag_info"))["rosbag2_bagfile_information"];
      ASSERT_TRUE(y.IsMap());
      EXPECT_EQ(y["version"].as<int>(), 5);
      for (const char* k : {"storage_identifier", "duration", "starting_time", "message_count", "topics_with_message_count",
                            "compression_format", "compression_mode", "relative_file_paths", "files"})
        EXPECT_TRUE(y[k].IsDefined()) << k;
      ASSERT_TRUE(y["files"].IsSequence() && y["files"].size() == 1u);
      EXPECT_EQ(y["files"][0]["path"].as<std::string>(), fs::path(path).filename().string());
      EXPECT_EQ(y["files"][0]["message_count"].as<std::uint64_t>(), y["message_count"].as<std::uint64_t>());
      for (const auto& t : y["topics_with_message_count"])
        bag |= t["topic_metadata"]["name"].as<std::string>() == "/scan_high" &&
               !t["topic_metadata"]["offered_qos_profiles"].as<std::string>().empty();
    }
  }
  EXPECT_TRUE(config);
  EXPECT_TRUE(bag);
  for (const auto& [id, c] : r.channels()) {
    EXPECT_TRUE(c.metadata.count("offered_qos_profiles")) << c.topic;
    EXPECT_EQ(c.message_encoding, c.topic.rfind("/attentiond/", 0) == 0 ? "json" : "cdr") << c.topic;
  }
  fs::remove(path);
}

TEST(Record, WithoutRecordEnabledThereIsNoSinkAndNoOps) {
  Daemon1 run{Options{}};
  const json none = run.probe->ask({{"id", 1}, {"op", "record_start"}, {"path", temp("never.mcap")}});
  EXPECT_EQ(none["error"]["code"], "unknown_op") << none.dump();
  EXPECT_TRUE(run.record_state().is_null());
  EXPECT_FALSE(fs::exists(temp("never.mcap")));
}

TEST(Record, ASizeLimitAFullDiskAndAFailingWriteStopTheRecordingNotTheDaemon) {
  const std::string limited = temp("limited.mcap"), cut = temp("cut.mcap");
  Options o;
  o.record_path = limited;
  o.config_path = temp("cfg.yaml");
  {
    std::ofstream f(o.config_path);
    f << "daemon: {realtime: off}\nsim: {scenario: config/scenarios/demo.yaml}\n"
         "devices: {laser_low: {driver: sim}, laser_high: {driver: sim}, tof: {driver: sim}, colour: {driver: sim},"
         " odometry: {driver: sim}, joints: {driver: sim}}\nrecord: {max_file_mb: 2, chunk_kb: 512}\n";
  }
  Daemon1 run(o);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  json st = run.record_state()["state"];
  EXPECT_EQ(st["state"], "failed") << st.dump();
  EXPECT_NE(st["reason"].get<std::string>().find("max_file_mb"), std::string::npos) << st.dump();
  EXPECT_GT(st["lost"].get<std::uint64_t>(), 0u);
  {  // the file cut at the limit reads up to the cut
    att::mcap::Reader r(limited);
    const auto scan = r.read_messages([](const att::mcap::Message&) {});
    EXPECT_GT(scan.messages, 0u);
  }
  // a full disk at the start: a clear error, nothing recorded
  json full = run.probe->ask({{"id", 2}, {"op", "record_start"}, {"path", "/dev/full"}});
  EXPECT_EQ(full["error"]["code"], "io_error") << full.dump();
  EXPECT_NE(full["error"]["message"].get<std::string>().find("No space"), std::string::npos) << full.dump();
  EXPECT_EQ(run.probe->ask({{"id", 3}, {"op", "record_stop"}})["error"]["code"], "not_recording");
  // a write that fails in the middle (the file size limit of the process: EFBIG)
  ::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ::getrlimit(RLIMIT_FSIZE, &old);
  rlimit small = old;
  small.rlim_cur = 1500000;  // below max_file_mb
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const json start = run.probe->ask({{"id", 4}, {"op", "record_start"}, {"path", cut}});
  EXPECT_TRUE(start["ok"].get<bool>()) << start.dump();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  st = run.record_state()["state"];
  ::setrlimit(RLIMIT_FSIZE, &old);
  EXPECT_EQ(st["state"], "failed") << st.dump();
  EXPECT_NE(st["reason"].get<std::string>().find("too large"), std::string::npos) << st.dump();
  EXPECT_GT(st["lost"].get<std::uint64_t>(), 0u);
  {
    att::mcap::Reader r(cut);
    const auto scan = r.read_messages([](const att::mcap::Message&) {});
    EXPECT_GT(scan.messages, 0u);
    EXPECT_FALSE(scan.complete);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  int faults = 0;
  for (const auto& e : run.probe->events())
    if (e["event"] == "driver_fault" && e["device"] == "record") ++faults;
  EXPECT_EQ(faults, 3) << "max_file_mb, /dev/full, EFBIG";
  // the daemon still runs: status answers, the tracker still loops
  const json s1 = run.probe->ask({{"id", 5}, {"op", "status"}});
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const json s2 = run.probe->ask({{"id", 6}, {"op", "status"}});
  ASSERT_TRUE(s2["ok"].get<bool>());
  EXPECT_GT(s2["result"]["threads"]["tracker"]["loops"].get<std::uint64_t>(),
            s1["result"]["threads"]["tracker"]["loops"].get<std::uint64_t>());
  // the ops' other errors
  EXPECT_EQ(run.probe->ask({{"id", 7}, {"op", "record_start"}, {"path", 7}})["error"]["code"], "bad_args");
  const json again = run.probe->ask({{"id", 8}, {"op", "record_start"}, {"path", limited + ".2"}});
  EXPECT_TRUE(again["ok"].get<bool>()) << again.dump();  // the failed recording is replaced
  const json stop = run.probe->ask({{"id", 10}, {"op", "record_stop"}});
  ASSERT_TRUE(stop.value("ok", false)) << stop.dump();
  const json& ended = stop["result"];
  if (ended["state"] != "closed") {  // on a slow machine the new recording can reach its 2 MB first
    EXPECT_EQ(ended["state"], "failed") << stop.dump();
    EXPECT_NE(ended.value("reason", std::string()).find("max_file_mb"), std::string::npos) << stop.dump();
  }
  EXPECT_EQ(ended["path"], limited + ".2") << stop.dump();
  for (const auto& p : {limited, limited + ".2", cut, o.config_path}) fs::remove(p);
}
