// attentionctl: command-line client for attentiond's command socket.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include "tools/attentionctl/client.hpp"

using nlohmann::json;

namespace {

volatile std::sig_atomic_t g_stop = 0;

void usage(FILE* f) {
  std::fprintf(f,
               "usage: attentionctl [--socket PATH] [--json] [--timeout SEC] COMMAND [ARGS]\n"
               "\n"
               "Talks to attentiond over its command socket (newline-delimited JSON, docs/protocol.md).\n"
               "\n"
               "commands:\n"
               "  status                       uptime, drivers (health, rates, errors), queues, threads\n"
               "  persons                      current tracks: id, state, position, velocity\n"
               "  events [TOPIC...] [--count N] [--for SEC] [--since SEQ]   (--since: first the kept events after SEQ)\n"
               "                               print events as they happen (topics: persons pointing\n"
               "                               showing faults lifecycle; default all) until Ctrl-C\n"
               "  look-at person ID [--for SEC]\n"
               "  look-at point X Y Z [--frame odom|base] [--for SEC]\n"
               "  look-at cancel               override the gaze scheduler for a while / stop it\n"
               "  targets                      list pointing targets\n"
               "  targets set NAME X Y Z [NAME X Y Z ...]   replace the target list (odom frame, m)\n"
               "  targets clear\n"
               "  get [KEY]                    a parameter's value (no KEY: every key, live ones marked)\n"
               "  set KEY VALUE                change a live parameter (e.g. daemon.look_at_duration_s 3)\n"
               "  ping                         check the daemon answers\n"
               "  raw JSON                     send one request object as it is, print the response\n"
               "\n"
               "options:\n"
               "  --socket PATH   default $ATTENTIOND_SOCKET or /run/attentiond/attentiond.sock\n"
               "  --json          print the raw JSON result (one line per response / event)\n"
               "  --timeout SEC   response timeout (default 5)\n"
               "\n"
               "Exit status: 0 ok, 1 error response or connection failure, 2 usage.\n");
}

[[noreturn]] void die_usage(const std::string& msg) {
  std::fprintf(stderr, "attentionctl: error: %s (try --help)\n", msg.c_str());
  std::exit(2);
}

double num(const std::string& s, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || !end || *end) die_usage(std::string(what) + " must be a number, got '" + s + "'");
  return v;
}

std::string fmt_num(const json& v, int prec = 2) {
  if (v.is_null()) return "-";
  if (!v.is_number()) return v.dump();
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v.get<double>());
  return b;
}

void print_status(const json& r) {
  std::printf("attentiond %s, up %s s, mode %s, config %s\n", r.value("version", "?").c_str(),
              fmt_num(r["uptime_s"], 1).c_str(), r.value("mode", "?").c_str(), r.value("config", "?").c_str());
  std::printf("realtime: %s, memory locked: %s; persons: %d; clients: %d\n",
              r["realtime"].value("mode", "?").c_str(), r["realtime"].value("memory_locked", false) ? "yes" : "no",
              r.value("persons", 0), r["server"].value("clients", 0));
  std::printf("\n%-11s %-8s %-9s %8s %9s %7s %8s %6s  %s\n", "DEVICE", "DRIVER", "HEALTH", "RATE_HZ", "SAMPLES",
              "ERRORS", "AGE_S", "RECON", "REASON");
  for (auto& [role, d] : r["drivers"].items()) {
    std::printf("%-11s %-8s %-9s %8s %9llu %7llu %8s %6llu  %s\n", role.c_str(), d.value("driver", "").c_str(),
                d.value("health", "").c_str(), fmt_num(d["rate_hz"], 1).c_str(),
                static_cast<unsigned long long>(d.value("samples", 0ull)),
                static_cast<unsigned long long>(d.value("errors", 0ull)), fmt_num(d["last_sample_age_s"], 3).c_str(),
                static_cast<unsigned long long>(d.value("reconnects", 0ull)), d.value("reason", "").c_str());
  }
  std::printf("\n%-26s %-15s %5s %9s %8s %8s\n", "QUEUE", "POLICY", "DEPTH", "PUSHED", "DROPPED", "SKIPPED");
  for (const auto& q : r["queues"]) {
    std::printf("%-26s %-15s %5d %9llu %8llu %8llu\n", q.value("name", "").c_str(), q.value("policy", "").c_str(),
                q.value("depth", 0), static_cast<unsigned long long>(q.value("pushed", 0ull)),
                static_cast<unsigned long long>(q.value("dropped", 0ull)),
                static_cast<unsigned long long>(q.value("skipped", 0ull)));
  }
  std::printf("\n%-11s %-11s %4s %4s %7s %9s %10s %10s %8s\n", "THREAD", "POLICY", "PRIO", "RT", "PERIOD", "LOOPS",
              "LAST_US", "MAX_US", "OVERRUNS");
  for (auto& [name, t] : r["threads"].items()) {
    std::printf("%-11s %-11s %4d %4s %7s %9llu %10s %10s %8llu\n", name.c_str(), t.value("policy", "").c_str(),
                t.value("priority", 0), t.value("realtime", false) ? "yes" : "no",
                t.value("period_ms", 0) ? (std::to_string(t.value("period_ms", 0)) + "ms").c_str() : "event",
                static_cast<unsigned long long>(t.value("loops", 0ull)), fmt_num(t["last_loop_us"], 1).c_str(),
                fmt_num(t["max_loop_us"], 1).c_str(), static_cast<unsigned long long>(t.value("overruns", 0ull)));
  }
}

void print_persons(const json& r) {
  const auto& ps = r["persons"];
  if (ps.empty()) {
    std::printf("no persons\n");
    return;
  }
  std::printf("%4s %-9s %16s %16s %6s %6s %7s\n", "ID", "STATE", "POSITION_M", "VELOCITY_M_S", "RATE", "VERIF",
              "AGE_S");
  for (const auto& p : ps) {
    const std::string pos = "(" + fmt_num(p["position_m"][0]) + ", " + fmt_num(p["position_m"][1]) + ")";
    const std::string vel = "(" + fmt_num(p["velocity_m_s"][0]) + ", " + fmt_num(p["velocity_m_s"][1]) + ")";
    std::printf("%4u %-9s %16s %16s %6s %6d %7s\n", p.value("id", 0u), p.value("state", "").c_str(), pos.c_str(),
                vel.c_str(), fmt_num(p["detection_rate"]).c_str(), p.value("verifications", 0),
                fmt_num(p["age_s"], 1).c_str());
  }
}

std::string event_line(const json& e) {
  const std::string kind = e.value("event", "?");
  char b[512];
  const std::string t = fmt_num(e["t"], 2);
  if (kind.rfind("person_", 0) == 0) {
    std::snprintf(b, sizeof b, "[%s s] person %u %s at (%s, %s) m", t.c_str(), e.value("id", 0u), kind.c_str() + 7,
                  fmt_num(e["position_m"][0]).c_str(), fmt_num(e["position_m"][1]).c_str());
  } else if (kind == "pointing") {
    std::snprintf(b, sizeof b, "[%s s] person %u points at %s (distance %s m, %s deg)", t.c_str(),
                  e.value("person", 0u), e["target"].is_string() ? e["target"].get<std::string>().c_str() : "nothing",
                  fmt_num(e["distance_m"]).c_str(), fmt_num(e["angle_deg"], 1).c_str());
  } else if (kind == "showing") {
    std::snprintf(b, sizeof b, "[%s s] person %u shows %s (score %s)", t.c_str(), e.value("person", 0u),
                  e.value("object", "?").c_str(), fmt_num(e["score"]).c_str());
  } else if (kind == "driver_fault") {
    std::snprintf(b, sizeof b, "[%s s] FAULT %s: %s", t.c_str(), e.value("device", "?").c_str(),
                  e.value("reason", "").c_str());
  } else if (kind == "driver_recovered") {
    std::snprintf(b, sizeof b, "[%s s] %s recovered", t.c_str(), e.value("device", "?").c_str());
  } else {
    std::snprintf(b, sizeof b, "[%s s] %s", t.c_str(), e.dump().c_str());
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::string socket = std::getenv("ATTENTIOND_SOCKET") ? std::getenv("ATTENTIOND_SOCKET")
                                                        : "/run/attentiond/attentiond.sock";
  bool as_json = false;
  double timeout_s = 5;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--version") {
      std::printf("attentionctl %s\n", ATT_VERSION);
      return 0;
    } else if (a == "--json") {
      as_json = true;
    } else if (a == "--socket") {
      if (++i >= argc) die_usage("--socket needs a path");
      socket = argv[i];
    } else if (a == "--timeout") {
      if (++i >= argc) die_usage("--timeout needs seconds");
      timeout_s = num(argv[i], "--timeout");
    } else {
      args.push_back(a);
    }
  }
  if (args.empty()) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = args[0];
  std::vector<std::string> rest(args.begin() + 1, args.end());
  // options after the command
  auto take_opt = [&](const std::string& name) -> std::optional<std::string> {
    for (std::size_t i = 0; i < rest.size(); ++i) {
      if (rest[i] == name) {
        if (i + 1 >= rest.size()) die_usage(name + " needs a value");
        std::string v = rest[i + 1];
        rest.erase(rest.begin() + static_cast<long>(i), rest.begin() + static_cast<long>(i) + 2);
        return v;
      }
    }
    return std::nullopt;
  };

  std::string op;
  json req = json::object();
  long max_events = -1;
  double for_s = 0;
  if (cmd == "status" || cmd == "persons" || cmd == "ping") {
    op = cmd;
  } else if (cmd == "events") {
    op = "subscribe";
    if (auto n = take_opt("--count")) max_events = static_cast<long>(num(*n, "--count"));
    if (auto f = take_opt("--for")) for_s = num(*f, "--for");
    if (auto since = take_opt("--since")) {
      const double v = num(*since, "--since");
      if (v < 0 || v != std::floor(v)) die_usage("--since takes the last seq seen (an integer >= 0)");
      req["since"] = static_cast<std::uint64_t>(v);
    }
    if (!rest.empty()) req["topics"] = rest;
  } else if (cmd == "look-at" || cmd == "look_at") {
    op = "look_at";
    if (auto d = take_opt("--for")) req["duration_s"] = num(*d, "--for");
    const std::string frame = take_opt("--frame").value_or("odom");
    if (rest.empty()) die_usage("look-at needs person ID, point X Y Z or cancel");
    if (rest[0] == "person" && rest.size() == 2) {
      req["person"] = static_cast<unsigned>(num(rest[1], "person id"));
    } else if (rest[0] == "point" && rest.size() == 4) {
      req["point"] = {num(rest[1], "x"), num(rest[2], "y"), num(rest[3], "z")};
      req["frame"] = frame;
    } else if (rest[0] == "cancel" && rest.size() == 1) {
      req["cancel"] = true;
    } else {
      die_usage("look-at needs person ID, point X Y Z or cancel");
    }
  } else if (cmd == "targets") {
    op = "targets";
    if (!rest.empty() && rest[0] == "clear") {
      req["set"] = json::array();
    } else if (!rest.empty() && rest[0] == "set") {
      if ((rest.size() - 1) % 4 != 0 || rest.size() < 5) die_usage("targets set needs NAME X Y Z groups");
      json list = json::array();
      for (std::size_t i = 1; i < rest.size(); i += 4) {
        list.push_back({{"name", rest[i]},
                        {"position_m", {num(rest[i + 1], "x"), num(rest[i + 2], "y"), num(rest[i + 3], "z")}}});
      }
      req["set"] = list;
    } else if (!rest.empty()) {
      die_usage("targets takes no argument, set NAME X Y Z ..., or clear");
    }
  } else if (cmd == "get") {
    op = "get";
    if (rest.size() > 1) die_usage("get takes at most one KEY");
    if (rest.size() == 1) req["key"] = rest[0];
  } else if (cmd == "set") {
    op = "set";
    if (rest.size() != 2) die_usage("set needs KEY VALUE");
    req["key"] = rest[0];
    try {
      req["value"] = json::parse(rest[1]);
      if (!req["value"].is_primitive()) req["value"] = rest[1];
    } catch (...) {
      req["value"] = rest[1];
    }
  } else if (cmd == "raw") {
    if (rest.size() != 1) die_usage("raw needs one JSON object");
    try {
      req = json::parse(rest[0]);
    } catch (const std::exception& e) {
      die_usage(std::string("raw: not JSON: ") + e.what());
    }
    if (!req.is_object() || !req.contains("op") || !req["op"].is_string()) die_usage("raw needs {\"op\": ..}");
    op = req["op"].get<std::string>();
    req.erase("op");
  } else {
    die_usage("unknown command '" + cmd + "'");
  }

  try {
    att::ctl::Client c(socket, std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
    json resp = c.request(op, req);
    if (!resp.value("ok", false)) {
      const auto& e = resp["error"];
      if (as_json) std::printf("%s\n", resp.dump().c_str());
      std::fprintf(stderr, "attentionctl: %s: %s\n", e.value("code", "error").c_str(), e.value("message", "").c_str());
      return 1;
    }
    const json& r = resp["result"];
    if (cmd == "events") {
      std::signal(SIGINT, [](int) { g_stop = 1; });
      std::signal(SIGTERM, [](int) { g_stop = 1; });
      if (!as_json) std::fprintf(stderr, "subscribed to %s; Ctrl-C stops\n", r["topics"].dump().c_str());
      if (!as_json && r.contains("complete") && !r["complete"].get<bool>()) {
        std::fprintf(stderr, "attentiond: the history does not reach back to --since: lost %s\n", r["lost"].dump().c_str());
      }
      long seen = 0;
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(for_s * 1000));
      while (!g_stop && (max_events < 0 || seen < max_events)) {
        if (for_s > 0 && std::chrono::steady_clock::now() >= until) break;
        auto e = c.next(std::chrono::milliseconds(200));
        if (!e || !e->contains("event")) continue;
        ++seen;
        std::printf("%s\n", as_json ? e->dump().c_str() : event_line(*e).c_str());
        std::fflush(stdout);
      }
      return 0;
    }
    if (as_json) {
      std::printf("%s\n", r.dump().c_str());
      return 0;
    }
    if (cmd == "status") print_status(r);
    else if (cmd == "persons") print_persons(r);
    else if (cmd == "ping") std::printf("pong from attentiond %s (protocol %d)\n",
                                        c.greeting().value("version", "?").c_str(), c.greeting().value("protocol", 0));
    else if (cmd == "targets") {
      if (r["targets"].empty()) std::printf("no targets\n");
      for (const auto& t : r["targets"]) {
        std::printf("%-16s (%s, %s, %s) m\n", t.value("name", "").c_str(), fmt_num(t["position_m"][0]).c_str(),
                    fmt_num(t["position_m"][1]).c_str(), fmt_num(t["position_m"][2]).c_str());
      }
    } else if (cmd == "get" && r.contains("keys") && r["keys"].is_array()) {
      for (const auto& e : r["keys"]) {
        std::printf("%s = %s%s%s\n", e.value("key", "").c_str(), e["value"].dump().c_str(),
                    e.value("live", false) ? "  (live)" : "", e.value("pending_restart", false) ? "  (restart pending)" : "");
      }
    } else if (cmd == "get" && r.contains("live") && r["live"].is_object()) {
      for (auto& [k, v] : r["live"].items()) std::printf("%s = %s\n", k.c_str(), v.dump().c_str());
    } else if (cmd == "get" || cmd == "set") {
      std::printf("%s = %s%s%s\n", r.value("key", "").c_str(), r["value"].dump().c_str(),
                  cmd == "get" && r.value("live", false) ? "  (live)" : "",
                  r.value("pending_restart", false) ? "  (restart pending)" : "");
    } else {
      std::printf("%s\n", r.dump(2).c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "attentionctl: error: %s\n", e.what());
    return 1;
  }
}
