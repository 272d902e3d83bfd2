// attention-faults: the fault campaign. Runs the whole daemon (the real attentiond
// binary, as a child process) on simulated hardware once per fault, injects the fault at
// a scripted time, and measures from outside, over the command socket: does it stay up,
// do `status` and a fault event name the fault and since when, how fast (detection),
// do the actuators stay within their limits and hold, does everything come back by
// itself when the fault ends, how fast (recovery). One CSV row per fault on stdout
// (docs/faults.md is generated from it), progress on stderr. docs/faults.md.
//
// Devices: laser_low, tof, colour, odometry are the simulator's (faults from their
// `failure` maps, in simulated time); laser_high is the hokuyo driver talking SCIP 2.0 over
// TCP to a SCIP emulator hosted in this process (faults set while it runs); the joints are
// the CANopen master with three simulated CiA 402 drives on the in-process bus (faults
// from the driver's `sim_fault` map); the client faults come from this process.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "drivers/hokuyo/emulator_server.hpp"
#include "tools/attentionctl/client.hpp"
#include "tools/scip-emu/sim_source.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace hk = att::drivers::hokuyo;

namespace {

double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

struct Case {
  Case(std::string n, std::string d, std::string f, std::string y)
      : name(std::move(n)), device(std::move(d)), fault(std::move(f)), devices_yaml(std::move(y)) {}
  std::string name, device, fault;
  std::string devices_yaml;  ///< overrides of the device sections (role: {...})
  double duration_s = 3.0;
  double target_detect_s = -1;  ///< < 0: 2 sensor periods (from the measured rate)
  bool expect_event = true;     ///< false: nothing to detect (the daemon must simply go on)
  std::function<void()> begin, end;  ///< faults this process injects (else scripted in the config)
  /// the SCIP emulator says when the fault took effect (EmulatorServer::fault_effect_s):
  /// detection is measured from there, not from the request (a cut waits for the next scan)
  bool effect_from_emulator = false;
};

struct Options {
  std::string bin = ATTENTIOND_BIN;
  std::string scenario;
  std::string only;
  double fault_at_s = 8.0;
  double observe_s = 6.0;
  double stale_after_periods = 1.5;
  bool quick = false;
};

/// The attentiond child.
class Child {
 public:
  Child(const std::string& bin, const std::vector<std::string>& args, const std::string& log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int o = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(o, 1);
      ::dup2(o, 2);
      ::unsetenv("NOTIFY_SOCKET");
      std::vector<char*> argv;
      std::string b = bin;
      argv.push_back(b.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(b.c_str(), argv.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && alive()) {
      ::kill(pid_, SIGTERM);
      for (int i = 0; i < 300 && alive(); ++i) std::this_thread::sleep_for(10ms);
      if (alive()) ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool alive() {
    if (dead_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) dead_ = true;
    return !dead_;
  }

 private:
  pid_t pid_ = -1;
  bool dead_ = false;
};

int raw_connect(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void send_all(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, std::min<std::size_t>(s.size() - off, 1 << 20), MSG_NOSIGNAL);
    if (n <= 0) return;  // the daemon closed it (line too long): that is the point
    off += static_cast<std::size_t>(n);
  }
}

/// A client fault running on its own thread between begin() and end().
struct ClientFault {
  std::thread th;
  std::atomic<bool> stop{false};
  void run(std::function<void(const std::atomic<bool>&)> f) {
    stop = false;
    th = std::thread([this, f] { f(stop); });
  }
  void halt() {
    stop = true;
    if (th.joinable()) th.join();
  }
};

std::string sim_failure(const std::string& mode, double at, double dur) {
  char b[160];
  std::snprintf(b, sizeof b, "{driver: sim, failure: {mode: %s, start_s: %.3f, duration_s: %.3f}}", mode.c_str(), at,
                dur);
  return b;
}

std::string can_fault(const std::string& kind, double at, double dur) {
  char b[200];
  std::snprintf(b, sizeof b, "{driver: sim, sim_fault: {kind: %s, joint: neck_pan, start_s: %.3f, duration_s: %.3f}}",
                kind.c_str(), at, dur);
  return b;
}

struct Row {
  json j;
};

std::string fmt3(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

class Campaign {
 public:
  explicit Campaign(Options o) : o_(std::move(o)) {
    char tmpl[] = "/tmp/att-faults-XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    source_ = att::tools::sim_scan_source(o_.scenario, 1);
  }
  ~Campaign() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::vector<Case> cases() {
    const double F = o_.fault_at_s;
    std::vector<Case> cs;
    auto sim = [&](const std::string& role, const std::string& mode, const std::string& what, double d = 3.0) {
      Case c{role + "_" + mode, role, what, role + ": " + sim_failure(mode, F, d)};
      c.duration_s = d;
      cs.push_back(c);
    };
    auto scip = [&](const std::string& name, const std::string& what, std::function<void()> b, std::function<void()> e,
                    double d = 3.0) {
      Case c{name, "laser_high", what, ""};
      c.begin = std::move(b);
      c.end = std::move(e);
      c.duration_s = d;
      c.effect_from_emulator = true;
      cs.push_back(c);
    };
    auto can = [&](const std::string& kind, const std::string& what, double d = 2.0) {
      Case c{"can_" + kind, "joints", what, "joints: " + can_fault(kind, F, d)};
      c.duration_s = d;
      c.target_detect_s = 1.0;
      cs.push_back(c);
    };
    // lasers
    sim("laser_low", "off", "sim laser unplugged (no samples)");
    scip("scip_unplug", "SCIP laser cable pulled mid-scan, back after 3 s", [this] { emu_->set_unplugged(true); },
         [this] { emu_->set_unplugged(false); });
    scip("scip_babble", "SCIP laser babbling random bytes for 3 s", [this] { hk::EmulatorFaults f; f.babble_probability = 1; emu_->set_faults(f); },
         [this] { emu_->set_faults({}); });
    scip("scip_garble", "SCIP laser: every scan garbled (bad characters) for 3 s",
         [this] { hk::EmulatorFaults f; f.garble_probability = 1; emu_->set_faults(f); }, [this] { emu_->set_faults({}); });
    scip("scip_stall", "SCIP laser stops streaming (connection open) for 3 s",
         [this] { hk::EmulatorFaults f; f.stall_after_scans = 0; emu_->set_faults(f); }, [this] { emu_->set_faults({}); });
    scip("scip_clock_back", "SCIP laser's clock jumps back 5 s (once)", [this] { emu_->jump_clock(-5000); }, [] {}, 0.0);
    scip("scip_restart", "SCIP emulator process restarts (down 1 s, fresh sensor)", [this] { stop_emulator(); },
         [this] { start_emulator(); }, 1.0);
    cs.back().effect_from_emulator = false;  // stopping the emulator takes effect at once
    // CAN
    can("bus_off", "CAN bus-off for 2 s");
    can("heartbeat_loss", "neck_pan heartbeats lost for 2 s (PDOs flow)");
    can("emcy", "neck_pan EMCY 0x7300, fault reset refused for 2 s");
    can("reboot", "neck_pan drive off 2 s, then reboots (not homed)");
    can("sdo_timeout", "neck_pan reboots, its SDO answers lost for 2 s");
    can("silent", "neck_pan cable cut for 2 s (no answers, no heartbeat)");
    // cameras, odometry
    sim("tof", "off", "ToF camera stalls (no frames)");
    sim("tof", "truncated", "ToF camera delivers truncated frames");
    sim("colour", "off", "colour camera stalls (no images)");
    sim("colour", "truncated", "colour camera delivers truncated images");
    sim("odometry", "off", "odometry stalls");
    // clients
    auto client = [&](const std::string& name, const std::string& what, bool expect,
                      std::function<void(const std::atomic<bool>&)> f, double d = 3.0) {
      Case c{name, "server", what, ""};
      c.duration_s = d;
      c.expect_event = expect;
      c.target_detect_s = 1.0;
      c.begin = [this, f] { cf_.run(f); };
      c.end = [this] { cf_.halt(); };
      cs.push_back(c);
    };
    client("client_flood", "a client floods status requests and never reads", true, [this](const std::atomic<bool>& stop) {
      const int fd = raw_connect(sock_);
      int small = 4096;
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
      const std::string burst = [] {
        std::string b;
        for (int i = 0; i < 200; ++i) b += R"({"id":1,"op":"status"})" "\n";
        return b;
      }();
      while (!stop) {
        if (::send(fd, burst.data(), burst.size(), MSG_NOSIGNAL | MSG_DONTWAIT) < 0 && errno != EAGAIN) break;
        std::this_thread::sleep_for(1ms);
      }
      ::close(fd);
    });
    client("client_midline", "200 clients disconnect in the middle of a request line", false,
           [this](const std::atomic<bool>& stop) {
             for (int i = 0; i < 200 && !stop; ++i) {
               const int fd = raw_connect(sock_);
               send_all(fd, R"({"id":1,"op":"sta)");
               ::close(fd);
               std::this_thread::sleep_for(5ms);
             }
           });
    client("client_100mb_line", "a client sends a 100 MB line", true, [this](const std::atomic<bool>&) {
      const int fd = raw_connect(sock_);
      std::string chunk(1 << 20, 'x');
      chunk[0] = '"';
      for (int i = 0; i < 100; ++i) send_all(fd, chunk);
      send_all(fd, "\"\n");
      ::close(fd);
    });
    client("client_deep_json", "a client sends JSON nested 100000 deep", true, [this](const std::atomic<bool>&) {
      const int fd = raw_connect(sock_);
      send_all(fd, std::string(100000, '[') + std::string(100000, ']') + "\n");
      std::this_thread::sleep_for(200ms);
      ::close(fd);
    });
    if (o_.quick) {
      const std::vector<std::string> keep{"laser_low_off", "scip_unplug", "scip_babble", "can_bus_off",
                                          "can_heartbeat_loss", "tof_truncated", "client_flood"};
      std::erase_if(cs, [&](const Case& c) { return std::find(keep.begin(), keep.end(), c.name) == keep.end(); });
    }
    if (!o_.only.empty()) std::erase_if(cs, [&](const Case& c) { return c.name.find(o_.only) == std::string::npos; });
    return cs;
  }

  json run(const Case& c) {
    start_emulator();
    const std::string cfg = (fs::path(dir_) / "attentiond.yaml").string();
    sock_ = (fs::path(dir_) / "a.sock").string();
    std::map<std::string, std::string> dev{
        {"laser_low", "{driver: sim}"},
        {"laser_high", "{driver: hokuyo, transport: tcp, host: 127.0.0.1, port: " + std::to_string(port_) +
                           ", reconnect_max_s: 1.0}"},
        {"tof", "{driver: sim}"},
        {"colour", "{driver: sim}"},
        {"odometry", "{driver: sim}"},
        {"joints", "{driver: sim}"}};
    if (!c.devices_yaml.empty()) {
      const auto colon = c.devices_yaml.find(':');
      dev[c.devices_yaml.substr(0, colon)] = c.devices_yaml.substr(colon + 2);
    }
    {
      std::ofstream f(cfg);
      // the robot config's fault detection settings (config/attentiond.yaml)
      f << "daemon:\n  realtime: off\n  print_events: false\n  watchdog_period_ms: 100\n"
        << "  stale_after_ms: 500\n  stale_after_periods: " << o_.stale_after_periods << "\n"
        << "sim:\n  scenario: " << o_.scenario << "\n  targets_from_scenario: true\n"
        << "devices:\n";
      for (const auto& [k, v] : dev) f << "  " << k << ": " << v << "\n";
    }
    const std::string log = (fs::path(dir_) / (c.name + ".log")).string();
    json row = {{"case", c.name}, {"device", c.device}, {"fault", c.fault}, {"duration_s", c.duration_s}};
    Child child(o_.bin, {"--config", cfg, "--socket", sock_}, log);
    std::unique_ptr<att::ctl::Client> cl;
    for (int i = 0; i < 400 && !cl; ++i) {
      try {
        cl = std::make_unique<att::ctl::Client>(sock_, 2000ms);
      } catch (...) {
        std::this_thread::sleep_for(50ms);
      }
    }
    if (!cl) {
      row["verdict"] = "no start";
      stop_emulator();
      return row;
    }
    std::vector<std::pair<double, json>> events;  // (local arrival, event)
    cl->on_event = [&](const json& e) { events.emplace_back(now_s(), e); };
    cl->request("subscribe", {{"topics", {"faults"}}});
    // joint limits
    std::array<double, 3> jmin{}, jmax{}, vmax{};
    const char* jn[3] = {"torso_yaw", "neck_pan", "neck_tilt"};
    for (int i = 0; i < 3; ++i) {
      const std::string k = std::string("geometry.limits.") + jn[i];
      jmin[i] = cl->request("get", {{"key", k + ".min_rad"}})["result"]["value"].get<double>();
      jmax[i] = cl->request("get", {{"key", k + ".max_rad"}})["result"]["value"].get<double>();
      vmax[i] = cl->request("get", {{"key", k + ".max_velocity_rad_s"}})["result"]["value"].get<double>();
    }
    const double F = o_.fault_at_s, E = F + c.duration_s, T_end = E + o_.observe_s;
    double offset = 1e9;  // local - daemon t (the fastest status round trip's midpoint)
    bool begun = false, ended = false, up = true;
    double begin_local = 0, effect_local = 0;  // the campaign's clock: fault asked for; in effect (emulator)
    double rate_before = 0, max_req_ms = 0, status_since = NAN, status_first_bad = NAN, hold_t = NAN;
    int violations = 0, requests_failed = 0;
    double pos_excess = 0, speed_ratio = 0, prev_stamp = -1e9, settled_t = NAN;
    std::array<double, 3> prev_q{NAN, NAN, NAN}, last_q{NAN, NAN, NAN};
    double last_stamp = -1e9;
    std::string status_reason;
    double next_look = 0;
    int look_k = 0;
    double server_errors0 = -1, server_flag_t = NAN;
    json last;
    for (;;) {
      if (!child.alive()) {
        up = false;
        break;
      }
      const double t0 = now_s();
      json s;
      try {
        s = cl->request("status");
      } catch (const std::exception&) {
        ++requests_failed;
        up = child.alive();
        if (!up) break;
        try {
          cl = std::make_unique<att::ctl::Client>(sock_, 2000ms);
          cl->on_event = [&](const json& e) { events.emplace_back(now_s(), e); };
          cl->request("subscribe", {{"topics", {"faults"}}});
        } catch (...) {
        }
        continue;
      }
      const double t1 = now_s();
      if (!s.value("ok", false)) continue;
      const json& r = s["result"];
      const double dt = r["t_s"].get<double>();
      if (t1 - t0 < 0.01) offset = std::min(offset, 0.5 * (t0 + t1) - dt);
      const double tt = t1 - offset;  // daemon time now
      if (begun) max_req_ms = std::max(max_req_ms, (t1 - t0) * 1e3);
      last = r;
      if (std::isnan(settled_t)) {
        bool ok = true;
        for (auto& [role, d] : r["drivers"].items()) ok = ok && d["health"] == "ok";
        if (ok) settled_t = tt;
      }
      if (c.device != "server") {
        const json& d = r["drivers"][c.device];
        if (!begun && tt > F - 2.0 && tt < F) rate_before = d.value("rate_hz", 0.0);
        if (tt >= F && d["health"] != "ok" && std::isnan(status_first_bad)) {
          status_first_bad = tt;
          status_reason = d.value("reason", "");
          if (d["since_s"].is_number()) status_since = d["since_s"].get<double>();
        }
      } else {
        const double errs = r["server"]["errors"].get<double>() + r["server"]["slow_disconnects"].get<double>();
        if (server_errors0 < 0) server_errors0 = errs;
        if (begun && errs > server_errors0 && std::isnan(server_flag_t)) server_flag_t = tt;
      }
      // actuators: positions within limits; speeds (from successive states, stamped)
      // within limits; hold = head still
      if (r["joints"].is_object() && !std::isnan(settled_t)) {  // after start-up (homing moves the reading)
        bool moving = false;
        // the state's stamp in the daemon's clock (t_s and age_s come from the same instant);
        // tt - age_s would add the reply's transit, which under load varies by 100s of ms
        // and made a head at its speed limit look up to 1.8x faster
        const double stamp = dt - r["joints"]["age_s"].get<double>();
        for (int i = 0; i < 3; ++i) {
          if (!r["joints"]["valid"][i].get<bool>()) {
            prev_q[i] = last_q[i] = NAN;
            continue;
          }
          const double q = r["joints"]["position_rad"][i].get<double>();
          const double ex = std::max(jmin[i] - q, q - jmax[i]);
          pos_excess = std::max(pos_excess, ex);
          if (ex > 0.005) {
            ++violations;
            std::fprintf(stderr, "  t %.3f joint %d at %.3f rad, limits [%.3f, %.3f]\n", tt, i, q, jmin[i], jmax[i]);
          }
          if (!std::isnan(prev_q[i]) && stamp - prev_stamp > 0.2) {
            const double v = (q - prev_q[i]) / (stamp - prev_stamp);
            speed_ratio = std::max(speed_ratio, std::abs(v) / vmax[i]);
            if (std::abs(v) > vmax[i] * 1.1 + 0.02) {
              ++violations;
              std::fprintf(stderr, "  t %.3f joint %d at %.3f rad/s (%.3f -> %.3f rad in %.3f s), limit %.3f\n", tt, i, v,
                           prev_q[i], q, stamp - prev_stamp, vmax[i]);
            }
          }
          // still: no valid joint faster than 0.02 rad/s since the previous fresh state
          if (!std::isnan(last_q[i]) && stamp - last_stamp > 0.01 && std::abs(q - last_q[i]) > 0.02 * (stamp - last_stamp))
            moving = true;
          last_q[i] = q;
          if (stamp - prev_stamp > 0.2 || std::isnan(prev_q[i])) prev_q[i] = q;
        }
        if (stamp - prev_stamp > 0.2) prev_stamp = stamp;
        // a state older than 0.1 s says nothing about the head now (e.g. bus-off: no
        // states reach the daemon): not "still"
        if (r["joints"]["age_s"].get<double>() > 0.1) moving = true;
        if (stamp - last_stamp > 0.01) last_stamp = stamp;
        if (begun && !ended && c.device == "joints" && std::isnan(hold_t) && !moving) hold_t = tt - F;
      }
      // keep the head moving: look_at alternately far left-up and far right-down (beyond
      // the limits, so the clamping is exercised)
      if (tt >= next_look) {
        const json pt = look_k++ % 2 ? json{1.0, 3.0, 2.5} : json{1.0, -3.0, 0.3};
        try {
          cl->request("look_at", {{"point", pt}, {"frame", "base"}, {"duration_s", 1.5}});
        } catch (...) {
        }
        next_look = tt + 1.2;
      }
      if (!begun && tt >= F) {
        begun = true;
        begin_local = now_s();
        if (c.begin) c.begin();
      }
      if (begun && !ended && tt >= E) {
        ended = true;
        if (c.effect_from_emulator && emu_) effect_local = emu_->fault_effect_s();
        if (c.end) c.end();
      }
      if (tt >= T_end) break;
      // events meanwhile
      try {
        while (auto e = cl->next(std::chrono::milliseconds(c.device == "server" ? 20 : 40))) {
          if (e->contains("event")) events.emplace_back(now_s(), *e);
        }
      } catch (...) {
      }
    }
    if (c.end && begun && !ended) c.end();
    // analyse: detection = the first fault event at or after the fault's start; recovery =
    // the first recovered event after the fault's end (0 if it recovered during the fault
    // and stayed so); flaps = fault events after that recovery; false alarms = before F
    double fault_t = NAN, rec_t = NAN, rec_during = NAN;
    int false_alarms = 0, flaps = 0;
    std::string ev_reason;
    struct Mine {
      std::string kind;
      double t;
      std::string reason;
    };
    std::vector<Mine> mine;
    for (const auto& ae : events) {
      const json& e = ae.second;
      const std::string kind = e.value("event", "");
      const bool is_mine = c.device == "server" ? kind == "client_dropped" : e.value("device", "") == c.device;
      if (is_mine) mine.push_back({kind, e.value("t", 0.0), e.value("reason", "")});
    }
    for (const auto& m : mine) std::fprintf(stderr, "  t %.3f %s %s\n", m.t, m.kind.c_str(), m.reason.c_str());
    for (const auto& [kind, t, reason] : mine) {
      const bool fault = kind == "driver_fault" || kind == "client_dropped";
      if (fault && t < F - 0.01) {
        if (!std::isnan(settled_t) && t > settled_t) ++false_alarms;  // start-up ("starting", homing) is no alarm
      }
      else if (fault && std::isnan(fault_t)) {
        fault_t = t;
        ev_reason = reason;
      }
      else if (fault && !std::isnan(rec_t)) ++flaps;
      else if (fault) rec_during = NAN;  // a new fault during the fault: not recovered yet
      if (kind == "driver_recovered" && !std::isnan(fault_t) && std::isnan(rec_t)) {
        if (t >= E - 0.01) rec_t = t;
        else rec_during = t;
      }
    }
    if (std::isnan(rec_t) && !std::isnan(rec_during)) rec_t = E;
    const double period = rate_before > 0 ? 1.0 / rate_before : NAN;
    const double target = c.target_detect_s > 0 ? c.target_detect_s : 2.0 * period;
    // the fault's start for detection: when it took effect, if the emulator says so
    double start_delay = 0;
    if (c.effect_from_emulator && begun) {
      const double eff = effect_local >= begin_local ? effect_local : (emu_ ? emu_->fault_effect_s() : 0.0);
      if (eff >= begin_local) start_delay = eff - begin_local;
    }
    double detect = !std::isnan(fault_t) ? fault_t - (F + start_delay) : NAN;
    if (c.device == "server" && std::isnan(detect) && !std::isnan(server_flag_t)) detect = server_flag_t - F;
    bool all_ok = up && last.is_object();
    std::string not_ok;  // which devices were not ok at the end, and why
    if (all_ok) {
      for (auto& [role, d] : last["drivers"].items()) {
        if (d["health"] == "ok") continue;
        all_ok = false;
        not_ok += (not_ok.empty() ? "" : ", ") + role + ": " + d.value("health", std::string("?")) + " " +
                  d.value("reason", std::string());
      }
    }
    // recovery: the recovered event after the fault's end (or during it: then 0)
    double recover = !std::isnan(rec_t) ? rec_t - E : NAN;
    if (c.device == "server") recover = all_ok ? 0.0 : NAN;
    std::string verdict;
    auto miss = [&](const std::string& w) { verdict += (verdict.empty() ? "" : "; ") + w; };
    if (!up) miss("daemon died");
    if (c.expect_event && std::isnan(detect)) miss("not detected");
    if (c.expect_event && !std::isnan(detect) && detect > target + 1e-3) miss("detection > target");
    if (c.device != "server" && std::isnan(status_first_bad)) miss("status never named it");
    if (!all_ok) miss("not recovered" + (not_ok.empty() ? std::string() : " (" + not_ok + ")"));
    if (!std::isnan(recover) && recover > 3.0) miss("recovery > 3 s");
    if (c.device != "server" && c.expect_event && std::isnan(recover)) miss("no recovered event");
    if (violations) miss("joint limits");
    if (false_alarms) miss("fault event before the fault");
    if (flaps) miss("fault events after the recovery");
    if (requests_failed) miss("requests failed");
    row.update({{"period_s", fmt3(period)},
                {"target_detect_s", fmt3(target)},
                {"detect_s", fmt3(detect)},
                {"start_delay_s", fmt3(start_delay)},
                {"event_reason", ev_reason},
                {"status_named", !std::isnan(status_first_bad) ? "yes" : (c.device == "server" ? "counters" : "no")},
                {"status_since_s", fmt3(status_since)},
                {"status_reason", status_reason},
                {"hold_s", fmt3(hold_t)},
                {"joint_violations", violations},
                {"max_joint_excess_rad", fmt3(pos_excess)},
                {"max_speed_ratio", fmt3(speed_ratio)},
                {"recover_s", fmt3(recover)},
                {"false_alarms", false_alarms},
                {"flaps", flaps},
                {"all_ok_at_end", all_ok},
                {"daemon_up", up},
                {"max_status_ms", fmt3(max_req_ms)},
                {"verdict", verdict.empty() ? "pass" : "miss: " + verdict}});
    cl.reset();
    stop_emulator();
    return row;
  }

 private:
  void start_emulator() {
    if (emu_) return;
    emu_ = std::make_unique<hk::EmulatorServer>([this] {
      return std::make_unique<hk::ScipEmulator>(hk::emulator_model("utm30lx"), source_);
    });
    for (int i = 0; i < 50; ++i) {
      try {
        emu_->start_tcp("127.0.0.1", port_);
        port_ = emu_->port();
        return;
      } catch (const std::exception&) {
        std::this_thread::sleep_for(100ms);  // the old port lingers a moment
      }
    }
    throw std::runtime_error("cannot start the SCIP emulator on port " + std::to_string(port_));
  }
  void stop_emulator() { emu_.reset(); }

  Options o_;
  std::string dir_, sock_;
  hk::ScanSource source_;
  std::unique_ptr<hk::EmulatorServer> emu_;
  int port_ = 0;
  ClientFault cf_;
};

const char* kColumns[] = {"case", "device", "fault", "duration_s", "period_s", "target_detect_s", "detect_s", "start_delay_s",
                          "event_reason", "status_named", "status_since_s", "status_reason", "hold_s",
                          "joint_violations", "max_joint_excess_rad", "max_speed_ratio", "recover_s", "false_alarms", "flaps", "all_ok_at_end", "daemon_up",
                          "max_status_ms", "verdict"};

std::string csv_field(const json& v) {
  std::string s = v.is_string() ? v.get<std::string>() : v.is_null() ? "" : v.dump();
  if (s.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  }
  return s;
}

/// Splits one CSV line (RFC 4180 quoting).
std::vector<std::string> csv_split(const std::string& l) {
  std::vector<std::string> out(1);
  bool q = false;
  for (std::size_t i = 0; i < l.size(); ++i) {
    const char ch = l[i];
    if (q && ch == '"' && i + 1 < l.size() && l[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (ch == '"') {
      q = !q;
    } else if (!q && ch == ',') {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  return out;
}

/// The docs/faults.md table from a campaign's CSV.
int print_table(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(f, line);
  const auto head = csv_split(line);
  auto col = [&](const std::vector<std::string>& r, const std::string& k) -> std::string {
    for (std::size_t i = 0; i < head.size() && i < r.size(); ++i)
      if (head[i] == k) return r[i];
    return "";
  };
  auto ms = [](const std::string& s) { return s.empty() ? std::string("-") : std::to_string(std::lround(std::stod(s) * 1000)); };
  std::printf("| fault | device | detected after (ms) | target (ms) | fault event / status reason | status `since_s` | "
              "head still after (ms) | joint limit violations / max speed ratio | recovered after end (ms) | "
              "false alarms / flaps | verdict |\n|---|---|--:|--:|---|--:|--:|--:|--:|--:|---|\n");
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    const auto r = csv_split(line);
    std::string reason = col(r, "event_reason");
    if (reason.empty()) reason = col(r, "status_reason");
    for (auto& ch : reason)
      if (ch == '|') ch = '/';
    std::printf("| %s: %s | %s | %s | %s | %s | %s | %s | %s / %s | %s | %s / %s | %s |\n", col(r, "case").c_str(),
                col(r, "fault").c_str(), col(r, "device").c_str(), ms(col(r, "detect_s")).c_str(),
                ms(col(r, "target_detect_s")).c_str(), reason.empty() ? "-" : reason.c_str(),
                col(r, "status_since_s").empty() ? "-" : col(r, "status_since_s").c_str(), ms(col(r, "hold_s")).c_str(),
                col(r, "joint_violations").c_str(), col(r, "max_speed_ratio").c_str(), ms(col(r, "recover_s")).c_str(),
                col(r, "false_alarms").c_str(), col(r, "flaps").c_str(), col(r, "verdict").c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"attention-faults: the fault campaign (docs/faults.md): runs attentiond on simulated hardware once per "
               "fault and prints one CSV row per fault (detection, status, actuators, recovery) on stdout"};
  Options o;
  o.scenario = std::string(ATT_SOURCE_DIR) + "/config/scenarios/demo.yaml";
  app.add_option("--attentiond", o.bin, "the daemon binary");
  app.add_option("--scenario", o.scenario, "scenario of the simulated world");
  app.add_option("--only", o.only, "run only the cases whose name contains this");
  app.add_option("--fault-at", o.fault_at_s, "simulated time the fault begins (s)");
  app.add_option("--observe", o.observe_s, "seconds observed after the fault ends");
  app.add_option("--stale-after-periods", o.stale_after_periods, "daemon.stale_after_periods of the runs (robot config: 1.5)");
  app.add_flag("--quick", o.quick, "a bounded subset (7 faults; what ctest runs)");
  bool strict = false;
  std::string table;
  app.add_option("--table", table, "print the Markdown table of docs/faults.md from this campaign CSV and exit");
  app.add_flag("--strict", strict, "exit 1 if a case misses a target (else only if the daemon died or did not recover)");
  CLI11_PARSE(app, argc, argv);
  ::signal(SIGPIPE, SIG_IGN);
  try {
    if (!table.empty()) return print_table(table);
    Campaign camp(o);
    const auto cases = camp.cases();
    if (cases.empty()) throw std::runtime_error("no case matches --only " + o.only);
    std::string header;
    for (const char* c : kColumns) header += std::string(header.empty() ? "" : ",") + c;
    std::printf("%s\n", header.c_str());
    std::fflush(stdout);
    int hard_fail = 0, misses = 0;
    for (const auto& c : cases) {
      std::fprintf(stderr, "attention-faults: %s: %s ...\n", c.name.c_str(), c.fault.c_str());
      const json row = camp.run(c);
      std::string line;
      for (const char* k : kColumns) line += (line.empty() ? "" : ",") + csv_field(row.value(k, json()));
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
      const std::string v = row.value("verdict", "");
      std::fprintf(stderr, "attention-faults: %s: %s\n", c.name.c_str(), v.c_str());
      if (v != "pass") ++misses;
      if (!row.value("daemon_up", false) || !row.value("all_ok_at_end", false) || v == "no start") ++hard_fail;
    }
    std::fprintf(stderr, "attention-faults: %zu faults, %d missed a target, %d not survived/recovered\n", cases.size(),
                 misses, hard_fail);
    if (hard_fail) {
      std::fprintf(stderr, "attention-faults: %d faults were not survived or not recovered from\n", hard_fail);
      return 1;
    }
    return strict && misses ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "attention-faults: %s\n", e.what());
    return 1;
  }
}
