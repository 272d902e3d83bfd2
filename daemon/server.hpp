#pragma once
// The command server: a Unix stream socket speaking newline-delimited JSON
// (docs/protocol.md). One thread (epoll); never on a real-time path.
//
//  * On connect the server sends a greeting line naming the protocol version.
//  * Each request line {"id":..,"op":..,...} gets exactly one response line with the
//    same id: {"id":..,"ok":true,"result":{..}} or {"id":..,"ok":false,"error":
//    {"code":..,"message":..}}. Malformed JSON, unknown ops and bad arguments get an
//    error response; the connection stays open.
//  * Subscribed clients also receive event lines {"event":..,...} (no id).
//  * Each client has a bounded output buffer (daemon.client_buffer_bytes). A client
//    that stops reading is disconnected when it fills, with a logged reason; nothing
//    else ever waits for a client. Request lines longer than kMaxLineBytes are refused
//    and the client disconnected.
//  * A connection that has sent no request within the idle timeout
//    (daemon.client_idle_timeout_s) is closed with an "idle_timeout" error line; when
//    all max_clients slots are taken, a new client takes the slot of the oldest
//    connection that has never sent a request (it gets an "evicted" error line), and is
//    refused ("busy") only when every connected client has sent requests. So idle
//    connections cannot lock the behaviour layer out.
//  * No lost events: the server keeps the last event lines it sent (set_history, default
//    1024). `subscribe` with "since": SEQ (the last seq a client saw) replays, after
//    its response, every kept event after SEQ on the client's topics; the response says
//    whether the history still reached back that far ("complete") and which seqs were
//    lost otherwise. The greeting's "run" identifies this daemon run: seq numbers
//    restart with it. A client disconnected for not reading becomes a client_dropped
//    event (topic faults) that the other clients see.
//  * Peer credentials (SO_PEERCRED: pid, uid, gid) are logged on connect.
//  * The listening socket is either inherited (systemd socket activation) or created at
//    `path` (a stale socket file is replaced; a live one is an error) and removed at stop.
#include <atomic>
#include <bitset>
#include <deque>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/bind/daemon.hpp"
#include "daemon/events.hpp"
#include "daemon/queue.hpp"
#include "daemon/requests.hpp"
#include "daemon/threads.hpp"

namespace att::daemon {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::size_t kMaxLineBytes = 64 * 1024;

/// Thrown by a handler: becomes an error response {"code": code, "message": what()}.
class ApiError : public std::runtime_error {
 public:
  ApiError(std::string code, const std::string& message) : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

/// One request line, parsed (parse_request). Pure: no I/O, no state; fuzzed
/// (tests/fuzz/fuzz_request.cpp).
struct ParsedRequest {
  nlohmann::json id;         ///< the request's "id" (null if absent or unparsable)
  std::string op;            ///< empty when error_code is set
  nlohmann::json body;       ///< the whole request object
  std::string error_code;    ///< "" = ok; else parse_error / bad_request
  std::string error_message;
};
ParsedRequest parse_request(std::string_view line);
/// One JSON line as the server sends it: never throws; bytes that are not UTF-8 (a bad
/// request quoted in a parse error, a name from a config file) become U+FFFD.
std::string dump_line(const nlohmann::json& j);
/// The response line for an error (what the client gets for a bad request).
std::string error_response(const nlohmann::json& id, const std::string& code, const std::string& message);

/// The topics a subscribe/unsubscribe request names (all if it has no "topics"), as
/// indices into kTopics. Throws ApiError("bad_args") for anything else.
std::vector<std::size_t> requested_topics(const nlohmann::json& request);

struct ClientInfo {
  int fd = -1;
  int pid = -1, uid = -1, gid = -1;
  std::uint64_t id = 0;  ///< connection number
};

/// What the server asks of the rest of the daemon. Called on the server thread only.
class ServerBackend {
 public:
  virtual ~ServerBackend() = default;
  /// Handles every op except subscribe/unsubscribe/ping/help. Throws ApiError.
  virtual nlohmann::json handle(const std::string& op, const nlohmann::json& request) = 0;
  /// Hands every pending event to sink (drains the event rings).
  virtual void drain_events(const std::function<void(const Event&)>& sink) = 0;
  /// Time origin of event timestamps ("t" in seconds).
  virtual hal::Time origin() const = 0;
  /// Ops the backend knows (for the greeting and "unknown op" messages).
  virtual std::vector<std::string> ops() const = 0;
};

struct ServerStats {
  std::atomic<std::uint64_t> connections{0}, requests{0}, errors{0}, events_sent{0}, slow_disconnects{0};
  std::atomic<std::uint64_t> idle_disconnects{0};  ///< closed or evicted before any request
  std::atomic<std::uint64_t> refused{0};           ///< refused "busy": every slot held by an active client
  std::atomic<std::uint64_t> replayed{0};          ///< events re-sent to reconnecting clients
  std::atomic<int> clients{0};
};

class CommandServer {
 public:
  /// Creates/adopts the listening socket (throws std::runtime_error with the reason).
  /// limits: client_buffer_bytes, max_clients, client_idle_timeout_s, event_history.
  CommandServer(ServerBackend& backend, std::string path, int mode, std::vector<int> inherited_fds,
                const config::DaemonParams& limits, Doorbell& events_bell);
  ~CommandServer();
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;

  /// The server loop; returns when stop becomes true (checked at least every 100 ms).
  void run(const std::atomic<bool>& stop, LoopStats& stats);
  /// Closes every client and the listening socket; removes the socket file if we made it.
  void close_all();

  /// Where the server's own events (client_dropped) go, e.g. the daemon's output stream,
  /// which numbers them and hands them back through drain_events; set before run().
  void set_event_publisher(std::function<void(const Event&)> f) { publish_ = std::move(f); }
  /// This run's identity (random hex, in the greeting and subscribe responses).
  const std::string& run_id() const { return run_id_; }
  /// Lines printed to stdout for every event (the --fake console); set before run().
  void set_console(std::function<void(const Event&)> f) { console_ = std::move(f); }
  /// Requests from inside the daemon (daemon/requests.hpp), answered on this thread like
  /// a socket client's (no subscribe); its bell must be the one given to the ctor. Set
  /// before run().
  void set_requests(RequestChannel* ch) { requests_ = ch; }
  const ServerStats& stats() const { return stats_; }
  const std::string& path() const { return path_; }
  bool socket_activated() const { return activated_; }

 private:
  struct Client;
  void accept_clients();
  void on_readable(Client& c);
  void on_writable(Client& c);
  void handle_line(Client& c, const std::string& line);
  /// The response line to one request line; c == nullptr: an in-process request.
  std::string respond(Client* c, const std::string& line, std::vector<std::string>& replay);
  void send(Client& c, const std::string& line);
  void flush(Client& c);
  void drop(Client& c, const std::string& reason);
  void broadcast(const Event& e);
  void reap();
  void close_idle(hal::Time now);
  bool evict_idle();
  nlohmann::json subscribe(Client& c, const ParsedRequest& req, std::vector<std::string>& replay);

  ServerBackend& backend_;
  std::string path_;
  bool activated_ = false;
  bool created_ = false;
  int listen_fd_ = -1;
  int epoll_fd_ = -1;
  std::size_t buffer_bytes_;
  int max_clients_;
  Doorbell& bell_;
  std::vector<std::unique_ptr<Client>> clients_;
  std::uint64_t next_client_ = 1;
  std::function<void(const Event&)> console_;
  RequestChannel* requests_ = nullptr;
  hal::Duration idle_timeout_ = std::chrono::seconds(5);
  struct Kept {
    std::uint64_t seq;
    int topic;
    std::string line;
  };
  std::deque<Kept> history_;
  std::size_t history_limit_ = 1024;
  std::uint64_t forgotten_upto_ = 0;  ///< highest seq no longer in history_
  std::uint64_t last_seq_ = 0;        ///< highest seq broadcast
  std::function<void(const Event&)> publish_;
  std::string run_id_;
  ServerStats stats_;
};

}  // namespace att::daemon
