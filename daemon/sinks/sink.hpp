#pragma once
// A consumer of the daemon's output stream outside the real-time loops: MCAP recording,
// the Foxglove live view, ROS 2 (docs/architecture.md, "Output stream"). The command
// socket is the first consumer and is built by the daemon itself; every other one is a
// Sink, made by make_sinks() from the settings and options.
//
// Life of a sink (all calls from the daemon's wiring except run()):
//   1. make_sinks() builds it (config read and checked there: a bad key fails the start
//      like any other config error);
//   2. the output stream builds its port with the topics consumes() names;
//   3. attach(port, ctx) before any thread starts;
//   4. run() on its own thread, a row of the thread table named name() (SCHED_OTHER,
//      never real-time), until stop is set; it waits on port.bell() with a timeout of
//      at most 100 ms and calls ls.beat() every pass, like the other loops;
//   5. close() after every thread has joined.
// A sink never blocks a producer: what it cannot keep up with is dropped and counted
// by its port (status.sinks[].topics) and by the sink itself (status()).
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/output.hpp"
#include "daemon/requests.hpp"
#include "daemon/threads.hpp"
#include "hal/time.hpp"

namespace att::daemon {

struct Settings;
struct Options;
struct WiringEdge;

/// What a sink may use besides its port. Valid from attach() until close().
struct SinkContext {
  hal::Time origin{};                 ///< t = 0 of event times (the scenario start in fake mode)
  RequestChannel* requests = nullptr; ///< the socket's operations (get, set, look_at, status, ...)
  std::string run_id;                 ///< this daemon run (as in the socket's greeting)
  EventOut* events = nullptr;         ///< the sink's own event edge (e.g. a driver_fault of "record")
};

/// A socket operation a sink adds (docs/protocol.md): called on the server thread with
/// the request object; returns the result or throws ApiError (daemon/server.hpp).
struct SinkOp {
  std::string name;
  std::function<nlohmann::json(const nlohmann::json&)> handle;
};

class Sink {
 public:
  virtual ~Sink() = default;
  /// Sink, thread-table row and status name ("record", "foxglove", "ros2").
  virtual const char* name() const = 0;
  virtual Topics consumes() const = 0;
  /// Samples per sample-topic queue (scans, ToF, colour) this sink wants; 0 = the stream's default.
  virtual std::size_t sample_depth() const { return 0; }
  virtual void attach(SinkPort& port, const SinkContext& ctx) = 0;
  virtual void run(const std::atomic<bool>& stop, LoopStats& ls) = 0;
  virtual void close() {}
  /// The sink's own state for `status` (status.sinks[].state); any thread.
  virtual nlohmann::json status() const { return nlohmann::json::object(); }
  /// Socket operations of this sink (none by default).
  virtual std::vector<SinkOp> ops() { return {}; }
};

/// The output stream's edges for --print-wiring: what the producers (the device roles
/// built, the stages) publish and what each sink consumes.
std::vector<WiringEdge> output_wiring(const OutputStream& output, const std::vector<std::string>& roles);

/// Every sink the settings and options turn on, in a fixed order (daemon/sinks/sinks.cpp).
std::vector<std::unique_ptr<Sink>> make_sinks(const Settings& settings, const Options& opt);

}  // namespace att::daemon
