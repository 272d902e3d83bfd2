// Writes the seed corpus of the fuzz harnesses (tests/fuzz/corpus/<harness>/) from the
// project's own encoders, so the seeds are real protocol traffic: SCIP 2.0 replies of
// the emulator (clean and with its faults), the CAN traffic of a CANopen master bringing
// up three simulated CiA 402 drives, small ROS 1 bags of every supported message type,
// and command-socket requests. The YAML harnesses use the shipped config/ files directly.
//
//   fuzz_make_seeds OUTDIR      (tests/fuzz/corpus is what is committed)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/canopen/cia402_sim_drive.hpp"
#include "drivers/canopen/factory.hpp"
#include "drivers/canopen/inproc_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/hokuyo/scip_emulator.hpp"
#include "drivers/replay/rosbag.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
namespace att {
namespace {

void write_file(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

void scip_seeds(const fs::path& dir) {
  using namespace drivers::hokuyo;
  auto source = [](std::uint64_t seq, double, std::vector<std::uint32_t>& r, std::vector<std::uint32_t>& in) {
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = 500 + static_cast<std::uint32_t>((i * 37 + seq * 11) % 4000);
    for (std::size_t i = 0; i < in.size(); ++i) in[i] = 1000 + static_cast<std::uint32_t>(i % 300);
  };
  const std::vector<std::pair<std::string, std::string>> sessions = {
      {"info", "SCIP2.0\nVV\nPP\nII\n"},
      {"md_short", "BM\nMD0100020001003\n"},
      {"ms_cluster", "BM\nMS0000108003001\n"},
      {"me_intensity", "BM\nME0300050001002\n"},
      {"gd_single", "BM\nGD0000108001\n"},
      {"errors", "XX\nMDzz\nQT\nRS\nTM0\nTM1\nTM2\n"},
  };
  int n = 0;
  for (const char* faults : {"", "garble=0.5,checksum=0.5,truncate=0.3,status=0.3,seed=7"}) {
    for (const auto& [name, cmds] : sessions) {
      ScipEmulator emu(emulator_model("utm30lx"), source, parse_faults(faults));
      std::string out(1, static_cast<char>(n % 7 == 0 ? 0 : 13 * n));  // first byte: piece size
      out += emu.on_bytes(cmds, 0.0);
      for (int k = 1; k <= 3; ++k) out += emu.tick(k * emu.scan_period_s());
      write_file(dir / (name + (*faults ? "_faults" : "")), out);
      ++n;
    }
  }
}

void canopen_seeds(const fs::path& dir) {
  using namespace drivers::canopen;
  CanopenParams p;
  apply_geometry(p, hal::RobotGeometry());
  auto bus = InProcBus::create();
  std::vector<std::unique_ptr<Cia402SimDrive>> drives;
  for (std::size_t j = 0; j < hal::kJointCount; ++j) {
    drives.push_back(std::make_unique<Cia402SimDrive>(bus->endpoint("d" + std::to_string(j)), sim_drive_params_for(p.joints[j])));
  }
  CanopenMaster master(p, bus->endpoint("master", 1024));
  auto tap = bus->endpoint("tap", 8192);
  hal::Time t{};
  master.start_stepped(t);
  // records as fuzz_canopen reads them: [steps|flags][id lo][id hi][dlc][8 data][extra]
  std::string rec;
  auto record = [&](const CanFrame& f) {
    rec += static_cast<char>(1 | (f.extended ? 0x10 : 0) | (f.rtr ? 0x20 : 0));
    rec += static_cast<char>(f.id & 0xff);
    rec += static_cast<char>((f.id >> 8) & 0xff);
    rec += static_cast<char>(f.dlc);
    rec.append(reinterpret_cast<const char*>(f.data.data()), 8);
    rec += static_cast<char>((f.id >> 16) & 0x1f);
  };
  int file = 0;
  for (int ms = 1; ms <= 600; ++ms) {
    t += 1ms;
    for (auto& d : drives) d->step(t);
    master.step(t);
    if (ms == 200) {
      hal::JointCommand c;
      c.header.stamp = t;
      c.target_rad = {0.3, -0.2, 0.1};
      master.command(c);
    }
    CanFrame f;
    while (tap->receive(f, 0ms) == RxStatus::kOk) record(f);
    if (ms % 150 == 0) {
      // first byte: 0 = the records are the bring-up itself, 1 = after a bring-up
      write_file(dir / ("traffic_" + std::to_string(file)), std::string(1, file == 0 ? '\0' : '\1') + rec);
      ++file;
      rec.clear();
    }
  }
  master.stop();
}

void rosbag_seeds(const fs::path& dir) {
  using namespace drivers::replay;
  std::vector<std::string> compressions = {"none"};
  if (kBagSupportsBz2) compressions.push_back("bz2");
  if (kBagSupportsLz4) compressions.push_back("lz4");
  for (const std::string& comp : compressions) {
    const fs::path p = dir / ("small_" + comp + ".bag");
    fs::create_directories(dir);
    BagWriter w(p.string(), comp, 2048);
    const auto scan = w.add_connection("/scan", "sensor_msgs/LaserScan", kLaserScanMd5);
    const auto odom = w.add_connection("/odom", "nav_msgs/Odometry", kOdometryMd5);
    const auto legs = w.add_connection("/legs", "geometry_msgs/PoseArray", kPoseArrayMd5);
    const auto tf = w.add_connection("/tf", "tf2_msgs/TFMessage", kTfMessageMd5);
    std::vector<std::uint8_t> b;
    for (std::uint32_t i = 0; i < 4; ++i) {
      const RosTime t{100 + i, 5000000u * i};
      RosLaserScan s;
      s.header = {i, t, "laser"};
      s.angle_min = -1.0f;
      s.angle_max = 1.0f;
      s.angle_increment = 0.05f;
      s.range_max = 30.0f;
      for (int k = 0; k < 41; ++k) s.ranges.push_back(1.0f + 0.01f * static_cast<float>(k));
      serialize(s, b);
      w.write(scan, t, b);
      RosOdometry o;
      o.header = {i, t, "odom"};
      o.child_frame_id = "base_link";
      o.pose.position = {0.1 * i, 0, 0};
      serialize(o, b);
      w.write(odom, t, b);
      RosPoseArray a;
      a.header = {i, t, "laser"};
      a.poses.resize(2);
      a.poses[1].position = {1.0, 0.5, 0};
      serialize(a, b);
      w.write(legs, t, b);
      RosTfMessage m;
      m.transforms.resize(1);
      m.transforms[0].header = {i, t, "odom"};
      m.transforms[0].child_frame_id = "base_link";
      serialize(m, b);
      w.write(tf, t, b);
    }
    w.close();
  }
}

void request_seeds(const fs::path& dir) {
  const std::vector<std::pair<std::string, std::string>> lines = {
      {"ops", "{\"id\":1,\"op\":\"ping\"}\n{\"id\":2,\"op\":\"status\"}\n{\"id\":\"x\",\"op\":\"persons\"}\n"},
      {"subscribe", "{\"id\":1,\"op\":\"subscribe\",\"topics\":[\"persons\",\"faults\"]}\n"
                    "{\"id\":2,\"op\":\"unsubscribe\"}\n{\"op\":\"subscribe\",\"topics\":[\"nope\",3]}\n"},
      {"look_at", "{\"id\":3,\"op\":\"look_at\",\"point\":[2,1,1.5]}\r\n{\"id\":4,\"op\":\"look_at\",\"person\":1}\n"},
      {"set_get", "{\"id\":5,\"op\":\"set\",\"key\":\"gaze.weights.angle\",\"value\":2}\n"
                  "{\"id\":6,\"op\":\"get\",\"key\":\"daemon\"}\n"},
      {"bad", "{\"op\":\n[1,2]\n{\"id\":[{}],\"op\":7}\n\"\\u0000\"\n{\"id\":1e400,\"op\":\"ping\"}\n"},
  };
  for (const auto& [name, text] : lines) write_file(dir / name, text);
}

}  // namespace
}  // namespace att

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUTDIR  (writes OUTDIR/<harness>/...)\n");
    return argc == 2 ? 0 : 2;
  }
  const fs::path out(argv[1]);
  att::scip_seeds(out / "scip");
  att::canopen_seeds(out / "canopen");
  att::rosbag_seeds(out / "rosbag");
  att::request_seeds(out / "request");
  std::fprintf(stderr, "fuzz_make_seeds: wrote %s/{scip,canopen,rosbag,request}\n", out.c_str());
  return 0;
}
