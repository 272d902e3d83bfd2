// bench_record_daemon: what recording costs the running daemon (docs/recording.md).
// Runs `attentiond --fake --record FILE` (the demo scenario unless --scenario) --runs
// times and, over a window after a warm-up, measures the CPU time of the sink's `record`
// thread and of the whole process (/proc/<pid>/task/<tid>/schedstat, nanoseconds), the
// bytes the recording wrote in the window (status -> sinks[record].state.bytes) and what
// it lost or dropped. With --baseline each run is paired with one without --record, for
// the whole process's difference. One JSON object on stdout (every run and the min /
// median / max over runs), progress on stderr; exit 1 with a one-line reason on failure.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/common/cli.hpp"
#include "tools/common/proc.hpp"

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

[[noreturn]] void die(const std::string& why) {
  std::fprintf(stderr, "bench_record_daemon: error: %s\n", why.c_str());
  std::exit(1);
}

// CPU time in ns of every thread of pid (schedstat's first field) and of those named `name`
struct Cpu {
  long long total = 0, thread = 0;
  int threads_named = 0;
};
Cpu cpu(pid_t pid, const std::string& name) {
  Cpu c;
  for (const auto& [tid, th] : att::tools::thread_ticks(pid)) {
    c.total += th.cpu_ns;
    if (th.name == name) {
      c.thread += th.cpu_ns;
      ++c.threads_named;
    }
  }
  return c;
}

double loadavg1() {
  std::ifstream f("/proc/loadavg");
  double l = -1;
  f >> l;
  return l;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = att::tools::spawn_quiet(args);
  if (pid < 0) die("fork failed");
  return pid;
}

void stop(pid_t pid) { att::tools::stop_process(pid, std::chrono::seconds(10)); }

// one request on the command socket (retried while the daemon starts)
json request(const std::string& path, const std::string& line, pid_t pid) {
  std::string why;
  auto j = att::tools::socket_request(path, line, 300, pid, why);
  if (!j) die(why);
  return *j;
}

json record_sink(const json& status) {
  for (const auto& s : status["result"]["sinks"])
    if (s.value("name", "") == "record") return s;
  return json();
}

json stats(std::vector<double> v) {
  if (v.empty()) return json();
  std::sort(v.begin(), v.end());
  return {{"min", v.front()}, {"median", v[v.size() / 2]}, {"max", v.back()}, {"n", v.size()}};
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20, warmup = 8;
  int runs = 3;
  bool baseline = false, keep = false;
  std::string config = ATT_SOURCE_ROOT "/config/attentiond-fake.yaml", scenario, dir = "/tmp";
  try {
    for (att::tools::ArgCursor args(argc, argv); args.next();) {
      const std::string& a = args.option();
      if (a == "--help" || a == "-h") {
        std::printf(
            "usage: bench_record_daemon [--seconds N] [--warmup S] [--runs R] [--config FILE]\n"
            "                           [--scenario FILE] [--dir DIR] [--keep] [--baseline]\n"
            "CPU share of the record thread of `attentiond --fake --record FILE` (docs/recording.md):\n"
            "per run, over N s (20) after S s (8), the `record` thread's and the process's CPU time\n"
            "(/proc/<pid>/task/*/schedstat) as %% of one core, the bytes written in that window\n"
            "(MB/s, GB per minute), the thread's CPU per MB/s, messages written, lost, and dropped by\n"
            "the sink's queues in the window (a run that dropped did less work: its share is too\n"
            "low); then min / median / max over the R runs (3). JSON on stdout, progress on stderr.\n"
            "--config FILE   the daemon's config (the tree's config/attentiond-fake.yaml; its record.* keys apply)\n"
            "--dir DIR       where the recordings go (/tmp); removed after each run unless --keep\n"
            "--baseline      also run the daemon without --record each time: the process's difference\n");
        return 0;
      } else if (a == "--seconds") {
        seconds = args.real();
      } else if (a == "--warmup") {
        warmup = args.real();
      } else if (a == "--runs") {
        runs = args.integer();
      } else if (a == "--config") {
        config = args.value();
      } else if (a == "--scenario") {
        scenario = args.value();
      } else if (a == "--dir") {
        dir = args.value();
      } else if (a == "--keep") {
        keep = true;
      } else if (a == "--baseline") {
        baseline = true;
      } else {
        die("unknown option " + a);
      }
    }
  } catch (const std::invalid_argument& e) {
    die(e.what());
  }
  if (seconds <= 0 || warmup < 0 || runs < 1) die("--seconds must be > 0, --warmup >= 0, --runs >= 1");
  if (!std::ifstream(config)) die("cannot read the config " + config);

  const std::string tag = std::to_string(::getpid());
  const std::string sock = dir + "/bench-record-" + tag + ".sock";
  auto args = [&](const std::string& file) {
    std::vector<std::string> v{ATTENTIOND_BIN, "--fake", "--quiet", "--config", config, "--socket", sock,
                               "--log-level", "warn", "--duration",
                               std::to_string(static_cast<int>(warmup + seconds + 30))};
    if (!scenario.empty()) v.insert(v.end(), {"--scenario", scenario});
    if (!file.empty()) v.insert(v.end(), {"--record", file});
    return v;
  };

  json out{{"window_s", seconds}, {"warmup_s", warmup}, {"config", config}, {"runs", json::array()}};
  std::vector<double> rec_pct, proc_pct, base_pct, mb_s, per_mb;
  int incomplete = 0;
  for (int r = 0; r < runs; ++r) {
    json run{{"loadavg_1min_start", loadavg1()}};
    if (baseline) {
      std::fprintf(stderr, "bench_record_daemon: run %d/%d without recording (%.0f s)\n", r + 1, runs, warmup + seconds);
      const pid_t pid = spawn(args(""));
      request(sock, R"({"id":1,"op":"ping"})", pid);
      std::this_thread::sleep_for(std::chrono::duration<double>(warmup));
      const Cpu a = cpu(pid, "record");
      const auto t0 = Clock::now();
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      const Cpu b = cpu(pid, "record");
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      stop(pid);
      run["process_cpu_pct_without"] = 1e-7 * static_cast<double>(b.total - a.total) / wall;
      base_pct.push_back(run["process_cpu_pct_without"]);
    }
    const std::string file = dir + "/bench-record-" + tag + "-" + std::to_string(r) + ".mcap";
    std::fprintf(stderr, "bench_record_daemon: run %d/%d recording into %s (%.0f s)\n", r + 1, runs, file.c_str(),
                 warmup + seconds);
    const pid_t pid = spawn(args(file));
    request(sock, R"({"id":1,"op":"ping"})", pid);
    std::this_thread::sleep_for(std::chrono::duration<double>(warmup));
    const json s0 = record_sink(request(sock, R"({"id":2,"op":"status"})", pid));
    const Cpu a = cpu(pid, "record");
    const auto t0 = Clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    const Cpu b = cpu(pid, "record");
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const json s1 = record_sink(request(sock, R"({"id":3,"op":"status"})", pid));
    if (s0.is_null() || s1.is_null()) {
      stop(pid);
      die("no record sink in status");
    }
    if (a.threads_named != 1) {
      stop(pid);
      die("expected one thread named record, found " + std::to_string(a.threads_named));
    }
    const json st = request(sock, R"({"id":4,"op":"record_stop"})", pid);
    stop(pid);
    run["loadavg_1min_end"] = loadavg1();
    run["window_wall_s"] = wall;
    run["record_thread_cpu_pct"] = 1e-7 * static_cast<double>(b.thread - a.thread) / wall;
    run["process_cpu_pct"] = 1e-7 * static_cast<double>(b.total - a.total) / wall;
    const double bytes = s1["state"].value("bytes", 0.0) - s0["state"].value("bytes", 0.0);
    run["write_MB_s"] = bytes / 1e6 / wall;
    run["file_GB_per_min"] = bytes / 1e9 / wall * 60;
    run["messages_in_window"] = s1["state"].value("messages", 0) - s0["state"].value("messages", 0);
    if (st.value("ok", false)) {
      run["final"] = {{"messages", st["result"]["messages"]}, {"lost", st["result"]["lost"]},
                      {"bytes", st["result"]["bytes"]}, {"state", st["result"]["state"]}};
    } else {
      run["final"] = st;
    }
    // what the sink's queues dropped in the window: a run that dropped did less work
    json dropped = json::object();
    std::uint64_t dropped_total = 0;
    const json topics0 = s0.value("topics", json::object()), topics1 = s1.value("topics", json::object());
    for (const auto& [topic, t] : topics1.items()) {
      if (!t.is_object() || !t.contains("dropped")) continue;
      std::uint64_t before = 0;
      if (topics0.contains(topic) && topics0[topic].is_object()) before = topics0[topic].value("dropped", std::uint64_t{0});
      const std::uint64_t d = t.value("dropped", std::uint64_t{0}) - before;
      dropped[topic] = d;
      dropped_total += d;
    }
    run["dropped_in_window"] = dropped;
    run["complete"] = dropped_total == 0;
    if (run["write_MB_s"].get<double>() > 0)
      run["cpu_pct_per_MB_s"] = run["record_thread_cpu_pct"].get<double>() / run["write_MB_s"].get<double>();
    if (!keep) std::remove(file.c_str());
    rec_pct.push_back(run["record_thread_cpu_pct"]);
    proc_pct.push_back(run["process_cpu_pct"]);
    mb_s.push_back(run["write_MB_s"]);
    if (run.contains("cpu_pct_per_MB_s")) per_mb.push_back(run["cpu_pct_per_MB_s"]);
    if (dropped_total) ++incomplete;
    std::fprintf(stderr, "bench_record_daemon: run %d: record thread %.2f %%, process %.1f %%, %.1f MB/s, %llu dropped, load %.1f\n",
                 r + 1, run["record_thread_cpu_pct"].get<double>(), run["process_cpu_pct"].get<double>(),
                 run["write_MB_s"].get<double>(), static_cast<unsigned long long>(dropped_total),
                 run["loadavg_1min_end"].get<double>());
    out["runs"].push_back(run);
  }
  out["record_thread_cpu_pct"] = stats(rec_pct);
  out["process_cpu_pct"] = stats(proc_pct);
  if (baseline) out["process_cpu_pct_without"] = stats(base_pct);
  out["write_MB_s"] = stats(mb_s);
  out["cpu_pct_per_MB_s"] = stats(per_mb);
  out["runs_that_dropped"] = incomplete;
  if (incomplete)
    std::fprintf(stderr, "bench_record_daemon: %d of %d runs dropped samples (the record thread fell behind): their CPU "
                 "share is too low, compare cpu_pct_per_MB_s\n", incomplete, runs);
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
