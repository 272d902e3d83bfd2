// bench_liveview: the cost and the delay of the Foxglove live view (docs/liveview.md).
// Runs `attentiond --fake` (the demo scenario) twice: without the live view, then with it
// and one client subscribed to every channel (tools/liveview/ws_client.*, reading as
// fast as it can). Over the same window of each run it measures the CPU time of the
// whole process and of the "foxglove" thread (/proc/<pid>/task/*/stat), and in the second
// run, per channel, the messages, bytes and, for the sensor channels, how long after its
// sensor stamp each frame reached the client: receive time (steady clock) minus the
// steady-clock time of the message's log time (the sample's stamp; status gives the
// steady time of log time 0: sinks[foxglove].state.log_time_zero_steady_ns).
//   bench_liveview [--seconds N] [--warmup S] [--port P] [--scenario FILE]
// JSON on stdout, progress on stderr. Exit 1 with a reason when a run fails.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/common/cli.hpp"
#include "tools/common/proc.hpp"
#include "tools/liveview/ws_client.hpp"

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

[[noreturn]] void die(const std::string& why) {
  std::fprintf(stderr, "bench_liveview: error: %s\n", why.c_str());
  std::exit(1);
}

struct Ticks {
  long long total = 0, foxglove = 0;
};
Ticks ticks(pid_t pid) {
  Ticks t;
  for (const auto& [tid, th] : att::tools::thread_ticks(pid)) {
    t.total += th.ticks;
    if (th.name == "foxglove") t.foxglove += th.ticks;
  }
  return t;
}

int g_daemon_fifo = 0;  // --daemon-fifo: the daemon's non-real-time threads at SCHED_FIFO this (0 = as we are)

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = att::tools::spawn_quiet(args, g_daemon_fifo);
  if (pid < 0) die("fork failed");
  return pid;
}

void stop(pid_t pid) { att::tools::stop_process(pid, std::chrono::seconds(5)); }

// one request on the command socket
json request(const std::string& path, const std::string& line) {
  std::string why;
  auto j = att::tools::socket_request(path, line, 100, -1, why);
  if (!j) die(why);
  return *j;
}

struct Channel {
  std::string topic;
  std::uint64_t messages = 0, bytes = 0;
  std::vector<double> latency_ms;
};

json summary(std::vector<double> v) {
  if (v.empty()) return json();
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))]; };
  return {{"n", v.size()}, {"p50", q(0.5)}, {"p99", q(0.99)}, {"max", v.back()}};
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20, warmup = 4;
  int port = 18765;
  std::string scenario, trace;
  try {
    for (att::tools::ArgCursor args(argc, argv); args.next();) {
      const std::string& a = args.option();
      if (a == "--help" || a == "-h") {
        std::printf(
            "usage: bench_liveview [--seconds N] [--warmup S] [--port P] [--scenario FILE] [--trace CSV]\n"
            "                      [--daemon-fifo PRIO]\n"
            "CPU of attentiond --fake without and with the Foxglove live view and one client on\n"
            "every channel, and the delay from sensor stamp to client per channel (JSON on stdout).\n"
            "--trace CSV: one line per sensor frame received (t_s,topic,delay_ms).\n"
            "--daemon-fifo PRIO: start the daemon at SCHED_FIFO PRIO (its non-real-time threads\n"
            "inherit it; run this tool itself higher, e.g. chrt -f 2): on a machine shared with\n"
            "other work, to separate the live view's own delay from the machine's scheduling.\n");
        return 0;
      } else if (a == "--seconds") {
        seconds = args.real();
      } else if (a == "--warmup") {
        warmup = args.real();
      } else if (a == "--port") {
        port = args.integer();
      } else if (a == "--scenario") {
        scenario = args.value();
      } else if (a == "--daemon-fifo") {
        g_daemon_fifo = args.integer();
      } else if (a == "--trace") {
        trace = args.value();
      } else {
        die("unknown option " + a);
      }
    }
  } catch (const std::invalid_argument& e) {
    die(e.what());
  }
  const long hz = ::sysconf(_SC_CLK_TCK);
  const std::string sock = "/tmp/bench-liveview-" + std::to_string(::getpid()) + ".sock";
  auto args = [&](bool fox) {
    std::vector<std::string> v{ATTENTIOND_BIN, "--fake", "--quiet", "--socket", sock, "--log-level", "warn",
                               "--duration", std::to_string(static_cast<int>(warmup + seconds + 10))};
    if (!scenario.empty()) v.insert(v.end(), {"--scenario", scenario});
    if (fox) v.insert(v.end(), {"--foxglove", "127.0.0.1:" + std::to_string(port)});
    return v;
  };
  json out{{"window_s", seconds}, {"warmup_s", warmup}};

  // ---- run 1: without the live view ----
  {
    std::fprintf(stderr, "bench_liveview: run 1, no live view (%.0f s)\n", warmup + seconds);
    const pid_t pid = spawn(args(false));
    request(sock, R"({"id":1,"op":"ping"})");
    std::this_thread::sleep_for(std::chrono::duration<double>(warmup));
    const Ticks a = ticks(pid);
    const auto t0 = Clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    const Ticks b = ticks(pid);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    out["process_cpu_pct_without"] = 100.0 * static_cast<double>(b.total - a.total) / hz / wall;
    stop(pid);
  }

  // ---- run 2: the live view and one client on every channel ----
  std::fprintf(stderr, "bench_liveview: run 2, live view on 127.0.0.1:%d and one client (%.0f s)\n", port, warmup + seconds);
  const pid_t pid = spawn(args(true));
  const json st = request(sock, R"({"id":1,"op":"status"})");
  std::int64_t zero = 0;
  for (const auto& s : st["result"]["sinks"])
    if (s["name"] == "foxglove") zero = s["state"]["log_time_zero_steady_ns"].get<std::int64_t>();
  if (zero == 0) {
    stop(pid);
    die("no foxglove sink in status");
  }
  std::map<std::uint32_t, Channel> subs;  // subscription id (= channel id) -> channel
  try {
    att::tools::WsClient ws("127.0.0.1", port);
    std::vector<std::uint8_t> msg;
    bool binary = false;
    json subscribe{{"op", "subscribe"}, {"subscriptions", json::array()}};
    while (subs.empty() && ws.read(msg, binary, 5000)) {
      if (binary) continue;
      const json j = json::parse(msg.begin(), msg.end(), nullptr, false);
      if (j.value("op", "") != "advertise") continue;
      for (const auto& c : j["channels"]) {
        const auto id = c["id"].get<std::uint32_t>();
        subs[id].topic = c["topic"].get<std::string>();
        subscribe["subscriptions"].push_back({{"id", id}, {"channelId", id}});
      }
    }
    if (subs.empty()) throw std::runtime_error("no advertise");
    ws.send_text(subscribe.dump());
    const auto start = Clock::now();
    const auto w0 = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(warmup));
    const auto w1 = w0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    Ticks a, b;
    bool in = false;
    FILE* tf = trace.empty() ? nullptr : std::fopen(trace.c_str(), "w");
    while (Clock::now() < w1) {
      if (!in && Clock::now() >= w0) {
        a = ticks(pid);
        in = true;
      }
      if (!ws.read(msg, binary, 200)) {
        if (ws.closed()) throw std::runtime_error("the server closed the connection");
        continue;
      }
      const auto now = Clock::now();
      att::tools::MessageData md;
      if (!in || !binary || !att::tools::parse_message_data(msg, md)) continue;
      auto it = subs.find(md.subscription);
      if (it == subs.end()) continue;
      Channel& c = it->second;
      ++c.messages;
      c.bytes += md.size;
      if (md.subscription <= 4) {  // the sensor channels: scans, cloud, image
        const std::int64_t stamp = zero + static_cast<std::int64_t>(md.log_ns);
        c.latency_ms.push_back(1e-6 * static_cast<double>(now.time_since_epoch().count() - stamp));
        if (tf) std::fprintf(tf, "%.4f,%s,%.3f\n", std::chrono::duration<double>(now - w0).count(), c.topic.c_str(),
                             c.latency_ms.back());
      }
    }
    b = ticks(pid);
    if (tf) std::fclose(tf);
    out["process_cpu_pct_with"] = 100.0 * static_cast<double>(b.total - a.total) / hz / seconds;
    out["foxglove_thread_cpu_pct"] = 100.0 * static_cast<double>(b.foxglove - a.foxglove) / hz / seconds;
  } catch (const std::exception& e) {
    stop(pid);
    die(std::string("client: ") + e.what());
  }
  const json st2 = request(sock, R"({"id":2,"op":"status"})");
  for (const auto& s : st2["result"]["sinks"]) {
    if (s["name"] != "foxglove") continue;
    out["sink_latency_to_socket_ms"] = s["state"]["latency_to_socket"];
    out["stamp_to_output_stream_ms"] = s["state"]["stamp_to_output"];
    out["sink_topics"] = s["topics"];
    out["client_dropped"] = s["state"]["dropped_open_clients"];
  }
  stop(pid);
  json ch = json::object();
  for (const auto& [id, c] : subs) {
    json j{{"messages", c.messages}, {"rate_hz", static_cast<double>(c.messages) / seconds},
           {"kB_s", static_cast<double>(c.bytes) / 1000.0 / seconds}};
    if (!c.latency_ms.empty()) j["stamp_to_client_ms"] = summary(c.latency_ms);
    ch[c.topic] = j;
  }
  out["channels"] = ch;
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
