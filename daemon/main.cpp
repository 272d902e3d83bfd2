// attentiond: the joint-attention perception daemon. See --help and docs/.
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/src/reader.hpp"
#include "daemon/daemon.hpp"
#include "daemon/log.hpp"
#include "daemon/paths.hpp"
#include "daemon/sdnotify.hpp"
#include "daemon/sinks/foxglove_config.hpp"
#include "drivers/registry.hpp"
#include "hal/malloc_tuning.hpp"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitConfig = 78;  // EX_CONFIG: systemd does not restart on it (RestartPreventExitStatus)

void usage(FILE* f) {
  std::fprintf(f,
               "usage: attentiond [--fake [--scenario FILE]] [--config FILE] [--socket PATH] [OPTIONS]\n"
               "\n"
               "Joint-attention perception daemon: tracks people with two laser scanners, verifies them\n"
               "with a camera and recognises pointing and showing gestures with a ToF camera.\n"
               "\n"
               "  --fake             every device on simulated hardware (default config attentiond-fake.yaml,\n"
               "                     default scenario scenarios/demo.yaml); perception events go to stdout\n"
               "  --scenario FILE    scenario for the simulated world (with --fake)\n"
               "  --config FILE      config file (default /etc/attentiond/attentiond.yaml; in the build\n"
               "                     tree config/attentiond.yaml)\n"
               "  --socket PATH      command socket (default from the config: /run/attentiond/attentiond.sock)\n"
               "  --duration SEC     stop cleanly after SEC seconds\n"
               "  --once             stop cleanly when the scenario ends (with --fake)\n"
               "  --ros2             publish on ROS 2 over DDS (the config's ros2: section; docs/ros2.md)\n"
               "  --quiet            do not print perception events on stdout\n"
               "  --events           print perception events on stdout (also without --fake)\n"
               "  --log-level LEVEL  trace|debug|info|warn|error|critical|off (default from the config)\n"
               "  --debug-dir DIR    write a PNG debug view for every pointing and showing event into DIR\n"
               "  --foxglove ADDR:PORT  Foxglove WebSocket live view on ADDR:PORT (docs/liveview.md)\n"
               "                     (created if missing): pointing-<stamp>-p<person>.png like the paper's\n"
               "                     Fig. 3, showing-<stamp>-p<person>.png (cluster in depth, box and matches)\n"
               "  --record FILE      record every sensor input, the tracks and events into FILE (MCAP,\n"
               "                     docs/recording.md); the socket ops record_start/record_stop also do\n"
               "  --replay FILE      every device replays its topic of FILE (MCAP: ours or rosbag2's) in\n"
               "                     real time (config replay.rate, replay.topics); not with --fake\n"
               "  --check-config     load and validate the config (and the devices it selects), then exit\n"
               "  --print-schema     print every config key (type, unit, range, default, description) as\n"
               "                     Markdown; with --json as JSON. Without --config: both shipped configs\n"
               "  --print-wiring     print every edge between the threads (from, to, primitive, overflow\n"
               "                     policy) as a Markdown table, for the devices the config selects\n"
               "  --version          print the version and exit\n"
               "  --help             this text\n"
               "\n"
               "Signals: SIGTERM/SIGINT stop (within 1 s), SIGHUP reloads the live parameters.\n"
               "Exit status: 0 ok, 1 runtime failure, 2 usage, 78 configuration error.\n");
}

std::string md_escape(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

int print_schema(const att::daemon::Options& base, bool as_json) {
  att::config::SchemaLog log;
  std::vector<std::string> files;
  if (!base.config_path.empty()) files.push_back(base.config_path);
  else files = {att::daemon::default_config(false), att::daemon::default_config(true)};
  for (const auto& f : files) {
    att::daemon::Options o = base;
    o.config_path = f;
    o.fake = f.find("fake") != std::string::npos;
    o.schema = &log;
    try {
      att::daemon::Daemon d(o);
    } catch (const att::config::ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      // a real device missing on this machine: the keys read so far are recorded
      std::fprintf(stderr, "attentiond: note: %s: %s (schema of the remaining devices incomplete)\n", f.c_str(), e.what());
    }
  }
  if (as_json) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& k : log.keys()) {
      arr.push_back({{"key", k.key}, {"type", k.type}, {"unit", k.unit}, {"default", k.default_text},
                     {"range", k.range_text}, {"description", k.description}});
    }
    std::printf("%s\n", arr.dump(2).c_str());
    return 0;
  }
  std::printf("| key | type | unit | default | range | description |\n|---|---|---|---|---|---|\n");
  for (const auto& k : log.keys()) {
    std::printf("| `%s` | %s | %s | %s | %s | %s |\n", k.key.c_str(), k.type.c_str(), md_escape(k.unit).c_str(),
                md_escape(k.default_text).c_str(), md_escape(k.range_text).c_str(), md_escape(k.description).c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  att::hal::keep_frame_buffers_on_the_heap();  // before any thread: per-frame buffers are reused
  att::daemon::Options opt;
  bool check = false, schema = false, as_json = false, wiring = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "attentiond: error: %s needs %s\n", a.c_str(), what);
        std::exit(kExitUsage);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--version") {
      std::printf("attentiond %s (protocol 1; drivers:", ATT_VERSION);
      for (const auto& f : att::drivers::builtin_driver_families()) std::printf(" %s", f.c_str());
      std::printf(")\n");
      return 0;
    } else if (a == "--fake") {
      opt.fake = true;
    } else if (a == "--scenario") {
      opt.scenario = value("a file");
    } else if (a == "--config") {
      opt.config_path = value("a file");
    } else if (a == "--socket") {
      opt.socket_path = value("a path");
    } else if (a == "--duration") {
      const std::string v = value("seconds");
      char* end = nullptr;
      opt.duration_s = std::strtod(v.c_str(), &end);
      if (!end || *end || opt.duration_s <= 0) {
        std::fprintf(stderr, "attentiond: error: --duration needs a positive number of seconds, got '%s'\n", v.c_str());
        return kExitUsage;
      }
    } else if (a == "--once") {
      opt.exit_at_scenario_end = true;
    } else if (a == "--ros2") {
      opt.ros2 = true;
    } else if (a == "--quiet") {
      opt.print_events = 0;
    } else if (a == "--events") {
      opt.print_events = 1;
    } else if (a == "--log-level") {
      opt.log_level = value("a level");
    } else if (a == "--debug-dir") {
      opt.debug_dir = value("a directory");
    } else if (a == "--foxglove") {
      opt.foxglove = value("ADDR:PORT");
      try {
        att::daemon::FoxgloveParams probe;
        att::daemon::apply_listen_flag(opt.foxglove, probe);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "attentiond: error: %s\n", e.what());
        return kExitUsage;
      }
    } else if (a == "--record") {
      opt.record_path = value("a file");
    } else if (a == "--replay") {
      opt.replay_path = value("a file");
    } else if (a == "--check-config") {
      check = true;
    } else if (a == "--print-schema") {
      schema = true;
    } else if (a == "--print-wiring") {
      wiring = true;
    } else if (a == "--json") {
      as_json = true;
    } else {
      std::fprintf(stderr, "attentiond: error: unknown option '%s' (try --help)\n", a.c_str());
      return kExitUsage;
    }
  }
  if (!opt.replay_path.empty() && opt.fake) {
    std::fprintf(stderr, "attentiond: error: --replay replaces the devices; it does not go with --fake\n");
    return kExitUsage;
  }
  if (!opt.scenario.empty() && !opt.fake) {
    std::fprintf(stderr, "attentiond: error: --scenario needs --fake\n");
    return kExitUsage;
  }

  // Signals are handled synchronously by this thread; every other thread inherits the
  // blocked mask.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGTERM);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  signal(SIGPIPE, SIG_IGN);

  att::daemon::init_logging(opt.log_level.empty() ? "info" : opt.log_level);
  int rc = 0;
  try {
    if (schema) return print_schema(opt, as_json);
    att::daemon::Daemon d(opt);
    if (wiring) {
      std::printf("| from | to | primitive | overflow |\n|---|---|---|---|\n");
      for (const auto& e : d.wiring())
        std::printf("| %s | %s | `%s` | %s |\n", e.from.c_str(), e.to.c_str(), e.primitive.c_str(), e.policy.c_str());
      att::daemon::shutdown_logging();
      return 0;
    }
    if (check) {
      std::printf("%s: ok\n", opt.config_path.empty() ? att::daemon::default_config(opt.fake).c_str()
                                                        : opt.config_path.c_str());
      att::daemon::shutdown_logging();
      return 0;
    }
    if (opt.fake) {
      std::printf("attentiond %s on simulated hardware; command socket %s%s\n", ATT_VERSION, d.socket_path().c_str(),
                  opt.exit_at_scenario_end ? "; stops when the scenario ends"
                  : opt.duration_s > 0     ? ""
                                           : "; Ctrl-C stops");
      std::fflush(stdout);
    }
    d.start();
    const timespec tick{0, 50 * 1000 * 1000};
    while (!d.finished()) {
      const int s = sigtimedwait(&sigs, nullptr, &tick);
      if (s == SIGTERM || s == SIGINT) {
        spdlog::info("signal {}: shutting down", strsignal(s));
        break;
      }
      if (s == SIGHUP) d.reload();
    }
    d.stop();
    rc = d.exit_code();
  } catch (const att::config::ConfigError& e) {
    std::fprintf(stderr, "attentiond: config error: %s\n", e.what());
    att::daemon::Notifier().status(std::string("config error: ") + e.what());
    rc = kExitConfig;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "attentiond: error: %s\n", e.what());
    rc = 1;
  }
  att::daemon::shutdown_logging();
  return rc;
}
