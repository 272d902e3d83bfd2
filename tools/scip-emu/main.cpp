// attention-scip-emu: a SCIP 2.0 laser scanner on TCP or a pty, serving synthetic scans
// (a room with two walking legs), with fault injection. For testing the hokuyo driver
// and for running attentiond against "hardware" on a laptop.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "drivers/hokuyo/emulator_server.hpp"
#include "tools/scip-emu/bag_source.hpp"
#include "tools/scip-emu/sim_source.hpp"

using namespace att::drivers::hokuyo;

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

// A 6 x 4 m room around the scanner and a person walking across at 2 m, legs swinging.
ScanSource synthetic(const SensorParams& p) {
  return [p](std::uint64_t, double t, std::vector<std::uint32_t>& r, std::vector<std::uint32_t>& in) {
    const double px = 2.0, py = 1.5 * std::sin(0.3 * t);
    const double swing = 0.15 * std::sin(2 * M_PI * 1.0 * t);
    const double lx[2] = {px + swing, px - swing}, ly[2] = {py + 0.1, py - 0.1};
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double a = p.step_angle_rad(p.amin + static_cast<int>(i));
      const double c = std::cos(a), s = std::sin(a);
      double d = 1e9;  // walls at x = 4, x = -2, y = +-2
      if (c > 1e-9) d = std::min(d, 4.0 / c);
      if (c < -1e-9) d = std::min(d, -2.0 / c);
      if (s > 1e-9) d = std::min(d, 2.0 / s);
      if (s < -1e-9) d = std::min(d, -2.0 / s);
      for (int k = 0; k < 2; ++k) {  // leg circles, radius 6 cm
        const double b = lx[k] * c + ly[k] * s;
        const double q = b * b - (lx[k] * lx[k] + ly[k] * ly[k] - 0.06 * 0.06);
        if (q >= 0 && b - std::sqrt(q) > 0) d = std::min(d, b - std::sqrt(q));
      }
      r[i] = static_cast<std::uint32_t>(d * 1000.0);
      in[i] = 2000;
    }
  };
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"attention-scip-emu: a SCIP 2.0 laser scanner emulator (TCP on loopback, or a pty) serving synthetic, simulated (--scenario) or recorded (--bag) scans"};
  std::string listen = "127.0.0.1:10940", pty, model = "utm30lx", faults, bag, topic = "/scan", scenario;
  int laser = 0;
  double seconds = 0;
  app.add_option("--tcp", listen, "listen on ADDRESS:PORT (port 0 = any free port)");
  app.add_option("--pty", pty, "serve on a pseudo-terminal instead; create a symlink to it at this path");
  app.add_option("--model", model, "utm30lx | ust10lx | urg04lx");
  app.add_option("--fault", faults,
                 "fault injection: garble=P,checksum=P,truncate=P,status=P,stall-after=N,drop-after=N,seed=N");
  app.add_option("--bag", bag, "serve the LaserScans of this ROS 1 bag (looping) instead of synthetic scans");
  app.add_option("--topic", topic, "the bag's LaserScan topic");
  app.add_option("--scenario", scenario, "serve the simulator's laser in this scenario (config/scenarios/*.yaml)");
  app.add_option("--laser", laser, "with --scenario: 0 = low laser (legs), 1 = high laser (torsos)")->check(CLI::Range(0, 1));
  app.add_option("--seconds", seconds, "stop after this many seconds (0 = until SIGINT/SIGTERM)");
  CLI11_PARSE(app, argc, argv);
  try {
    EmulatorModel m = emulator_model(model);
    const EmulatorFaults f = parse_faults(faults);
    ScanSource source = synthetic(m.params);
    if (!scenario.empty()) {
      if (model != "utm30lx") throw std::invalid_argument("--scenario renders a UTM-30LX (270 deg, 0.25 deg)");
      source = att::tools::sim_scan_source(scenario, laser);
      std::fprintf(stderr, "attention-scip-emu: simulated laser %d of %s\n", laser, scenario.c_str());
    }
    if (!bag.empty()) {
      auto scans = att::tools::load_bag_scans(bag, topic);
      m = scans->model;
      source = att::tools::bag_scan_source(scans);
      std::fprintf(stderr, "attention-scip-emu: %zu scans of %d beams from %s\n", scans->ranges_mm.size(),
                   m.params.amax + 1, bag.c_str());
    }
    EmulatorServer server([m, f, source] { return std::make_unique<ScipEmulator>(m, source, f); });
    if (!pty.empty()) {
      server.start_pty(pty);
      std::fprintf(stderr, "attention-scip-emu: %s on %s (-> %s)\n", m.params.model.c_str(), pty.c_str(),
                   server.pty_path().c_str());
    } else {
      const auto colon = listen.rfind(':');
      if (colon == std::string::npos) throw std::invalid_argument("--tcp wants ADDRESS:PORT");
      server.start_tcp(listen.substr(0, colon), std::stoi(listen.substr(colon + 1)));
      std::fprintf(stderr, "attention-scip-emu: %s on %s:%d\n", m.params.model.c_str(),
                   listen.substr(0, colon).c_str(), server.port());
    }
    std::printf("{\"port\": %d, \"pty\": \"%s\"}\n", server.port(), server.pty_path().c_str());
    std::fflush(stdout);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto t0 = std::chrono::steady_clock::now();
    while (!g_stop && (seconds <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds))) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    server.stop();
    std::fprintf(stderr, "attention-scip-emu: %llu connections, %llu scans sent\n",
                 static_cast<unsigned long long>(server.connections()), static_cast<unsigned long long>(server.scans_sent()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "attention-scip-emu: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
