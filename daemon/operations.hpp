#pragma once
// The command socket's operations (docs/protocol.md): status, persons, look_at,
// targets, get, set. The CommandServer (daemon/server.hpp) calls them through
// ServerBackend on the server thread; this class sees the daemon only through the
// narrow set of edges below, never its stages or devices.
//
//   reads:  the socket sink of the output stream (events, tracks, odometry, joints),
//           the StatusView (counters for `status`);
//   writes: look_at requests (gaze), targets (gesture), live settings (LiveSettings).
#include <functional>
#include <list>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/live_settings.hpp"
#include "daemon/output.hpp"
#include "daemon/server.hpp"
#include "daemon/stages/driver.hpp"
#include "daemon/stages/edges.hpp"
#include "daemon/threads.hpp"

namespace att::daemon {

/// Read-only counters `status` reports; filled by the wiring before the threads start.
struct StatusView {
  struct Queue {
    std::string name;
    std::string policy;
    std::size_t depth = 0;
    std::function<QueueCounters()> counters;
  };
  struct Counter {
    std::string name;  ///< key under "stages"
    const std::atomic<std::uint64_t>* value = nullptr;
  };
  std::string mode, config;
  nlohmann::json scenario;  ///< path (fake mode) or null
  hal::Time started_at{};
  config::RealtimeMode realtime = config::RealtimeMode::kOff;
  bool memory_locked = false;
  const std::list<DriverSlot>* drivers = nullptr;
  std::vector<Queue> queues;
  const std::list<TableThread>* threads = nullptr;
  std::vector<Counter> stages;
  const OutputStream* output = nullptr;
  std::map<std::string, std::function<nlohmann::json()>> sink_state;  ///< by sink name (daemon/sinks/)
  std::map<std::string, std::function<nlohmann::json(const nlohmann::json&)>> sink_ops;  ///< ops the sinks add
  const CommandServer* server = nullptr;
};

class Operations : public ServerBackend {
 public:
  /// The topics the socket sink consumes.
  static Topics consumes() { return topics({Topic::kEvents, Topic::kTracks, Topic::kOdometry, Topic::kJoints}); }

  struct Edges {
    SinkPort& sink;
    EventRing<LookAt>& look_at;
    Mailbox<std::vector<Target>>& targets;
  };
  Operations(Edges edges, LiveSettings& live, const SocketParams& params, std::vector<Target> targets,
             const StatusView& status, hal::Time origin);

  nlohmann::json handle(const std::string& op, const nlohmann::json& req) override;
  void drain_events(const std::function<void(const Event&)>& sink) override { e_.sink.drain_events(sink); }
  hal::Time origin() const override { return origin_; }
  std::vector<std::string> ops() const override;

  /// STATUS= text (watchdog thread: reads counters only).
  std::string status_line() const;

 private:
  nlohmann::json op_status();
  nlohmann::json op_persons();
  nlohmann::json op_look_at(const nlohmann::json& req);
  nlohmann::json op_targets(const nlohmann::json& req);
  nlohmann::json op_rearm(const nlohmann::json& req);
  const core::people::Tracks& tracks();

  Edges e_;
  LiveSettings& live_;
  const SocketParams& params_;
  std::vector<Target> targets_;  // the server thread's copy
  const StatusView& view_;
  hal::Time origin_;
  std::atomic<std::size_t> persons_{0};
};

}  // namespace att::daemon
