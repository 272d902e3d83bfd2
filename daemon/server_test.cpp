// The command server alone, against a stub backend: request parsing, and the client
// limit that idle connections cannot hold (issue 18, "limits on what comes in").
#include "daemon/server.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

namespace att::daemon {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

TEST(ParseRequest, GivesOpIdAndBody) {
  const ParsedRequest r = parse_request(R"({"id":[1,"a"],"op":"status","x":2})");
  EXPECT_TRUE(r.error_code.empty());
  EXPECT_EQ(r.op, "status");
  EXPECT_EQ(r.id, json::parse(R"([1,"a"])"));
  EXPECT_EQ(r.body.at("x"), 2);
}

TEST(ParseRequest, NamesWhatIsWrong) {
  EXPECT_EQ(parse_request("{\"op\":").error_code, "parse_error");
  EXPECT_EQ(parse_request("[1,2]").error_code, "bad_request");
  // found by fuzz_request: nlohmann throws out_of_range, not parse_error, for a number
  // too large for a double; it used to escape the server loop
  EXPECT_EQ(parse_request(R"({"id":1e400,"op":"ping"})").error_code, "parse_error");
  const ParsedRequest no_op = parse_request(R"({"id":7,"op":3})");
  EXPECT_EQ(no_op.error_code, "bad_request");
  EXPECT_EQ(no_op.id, 7);  // the id is echoed even when the op is bad
  EXPECT_TRUE(no_op.op.empty());
}

TEST(ErrorResponse, QuotesBytesThatAreNotUtf8WithoutThrowing) {
  // found by fuzz_request: the parse error quotes the bad bytes, and json::dump threw
  // type_error 316 on them, out of the server loop (the daemon terminated)
  const ParsedRequest r = parse_request("{\"op\":\"ping\"}\xff\xff");
  ASSERT_EQ(r.error_code, "parse_error");
  const std::string line = error_response(r.id, r.error_code, r.error_message);
  EXPECT_TRUE(json::accept(line));
  EXPECT_NE(line.find("\xef\xbf\xbd"), std::string::npos);  // U+FFFD
}

TEST(RequestedTopics, AllByDefaultKnownOnesOtherwise) {
  EXPECT_EQ(requested_topics(json::object()).size(), kTopics.size());
  EXPECT_EQ(requested_topics(json::parse(R"({"topics":["faults"]})")), std::vector<std::size_t>{3});
  EXPECT_THROW(requested_topics(json::parse(R"({"topics":["nope"]})")), ApiError);
  EXPECT_THROW(requested_topics(json::parse(R"({"topics":"faults"})")), ApiError);
  EXPECT_THROW(requested_topics(json::parse(R"({"topics":[1]})")), ApiError);
}

class StubBackend : public ServerBackend {
 public:
  json handle(const std::string& op, const json&) override {
    if (op == "echo") return {{"echo", true}};
    throw ApiError("unknown_op", "unknown op '" + op + "'");
  }
  /// What the output stream does: numbers the event and queues it for the server.
  void publish(Event e) {
    std::lock_guard<std::mutex> l(m_);
    e.seq = ++seq_;
    pending_.push_back(e);
  }
  void drain_events(const std::function<void(const Event&)>& sink) override {
    std::vector<Event> now;
    {
      std::lock_guard<std::mutex> l(m_);
      now.swap(pending_);
    }
    for (const Event& e : now) sink(e);
  }
  hal::Time origin() const override { return {}; }
  std::vector<std::string> ops() const override { return {"echo"}; }

 private:
  std::mutex m_;
  std::uint64_t seq_ = 0;
  std::vector<Event> pending_;
};

Event person_event(std::uint32_t id) {
  Event e;
  e.kind = EventKind::kPersonAppeared;
  e.person_id = id;
  return e;
}

/// A connected client socket with line reads that time out.
class Conn {
 public:
  explicit Conn(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    ok_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~Conn() { ::close(fd_); }
  Conn(const Conn&) = delete;
  Conn& operator=(const Conn&) = delete;
  bool connected() const { return ok_; }
  void send_line(const std::string& s) {
    const std::string l = s + "\n";
    ASSERT_EQ(::send(fd_, l.data(), l.size(), MSG_NOSIGNAL), static_cast<ssize_t>(l.size()));
  }
  /// The next line, or "" on timeout, "<eof>" when the server closed the connection.
  std::string line(std::chrono::milliseconds timeout = 3000ms) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (auto nl = buf_.find('\n'); nl != std::string::npos) {
        std::string l = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return l;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left <= 0ms) return "";
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char b[4096];
      const ssize_t n = ::recv(fd_, b, sizeof b, 0);
      if (n <= 0) return "<eof>";
      buf_.append(b, static_cast<std::size_t>(n));
    }
  }
  /// Sends a request and returns the response line (skipping nothing: no events here).
  json request(const std::string& r) {
    send_line(r);
    const std::string l = line();
    return l.empty() || l == "<eof>" ? json{{"no_response", l}} : json::parse(l);
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
  std::string buf_;
};

class ServerFixture : public ::testing::Test {
 protected:
  void start(int max_clients, hal::Duration idle_timeout, int history = 1024, int buffer_bytes = 1 << 16) {
    path_ = (std::filesystem::temp_directory_path() / ("att-server-test-" + std::to_string(::getpid()) + ".sock")).string();
    config::DaemonParams limits;
    limits.max_clients = max_clients;
    limits.client_idle_timeout_s = hal::to_seconds(idle_timeout);
    limits.event_history = history;
    limits.client_buffer_bytes = buffer_bytes;
    server_ = std::make_unique<CommandServer>(backend_, path_, 0600, std::vector<int>{}, limits, bell_);
    server_->set_event_publisher([this](const Event& e) { backend_.publish(e); });
    thread_ = std::thread([this] { server_->run(stop_, stats_); });
  }
  /// Publishes events as the daemon's threads would and wakes the server.
  void publish(std::uint32_t first_id, int n) {
    for (int i = 0; i < n; ++i) backend_.publish(person_event(first_id + static_cast<std::uint32_t>(i)));
    bell_.ring();
  }
  void TearDown() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    server_.reset();
  }
  /// A client that has read its greeting.
  std::unique_ptr<Conn> greeted() {
    auto c = std::make_unique<Conn>(path_);
    EXPECT_TRUE(c->connected());
    const std::string hello = c->line();
    EXPECT_NE(hello.find("\"hello\""), std::string::npos) << hello;
    return c;
  }

  StubBackend backend_;
  Doorbell bell_;
  std::string path_;
  std::unique_ptr<CommandServer> server_;
  std::atomic<bool> stop_{false};
  LoopStats stats_;
  std::thread thread_;
};

TEST_F(ServerFixture, RequestsGetOneResponseEachWithTheirId) {
  start(4, 10s);
  auto c = greeted();
  EXPECT_EQ(c->request(R"({"id":1,"op":"ping"})").at("result").at("pong"), true);
  EXPECT_EQ(c->request(R"({"id":2,"op":"echo"})").at("result").at("echo"), true);
  const json bad = c->request(R"({"id":3,"op":"nope"})");
  EXPECT_EQ(bad.at("id"), 3);
  EXPECT_EQ(bad.at("error").at("code"), "unknown_op");
  EXPECT_EQ(c->request("not json").at("error").at("code"), "parse_error");
  EXPECT_EQ(c->request(R"({"id":4,"op":"subscribe","topics":["x"]})").at("error").at("code"), "bad_args");
  EXPECT_EQ(c->request("{\"op\":\"\xff\"}").at("error").at("code"), "parse_error");
  EXPECT_EQ(c->request(R"({"id":1e400,"op":"ping"})").at("error").at("code"), "parse_error");
  EXPECT_EQ(c->request(R"({"id":5,"op":"ping"})").at("id"), 5);  // still connected
}

TEST_F(ServerFixture, IdleConnectionsGiveTheirSlotToANewClient) {
  start(3, 60s);  // timeout far away: only eviction can make room
  std::vector<std::unique_ptr<Conn>> idle;
  for (int i = 0; i < 3; ++i) idle.push_back(greeted());
  auto fresh = greeted();  // the server is full of idle connections: the oldest gives way
  EXPECT_EQ(fresh->request(R"({"id":1,"op":"ping"})").at("result").at("pong"), true);
  const std::string evicted = idle.front()->line();
  EXPECT_NE(evicted.find("\"evicted\""), std::string::npos) << evicted;
  EXPECT_EQ(idle.front()->line(), "<eof>");
  EXPECT_EQ(server_->stats().idle_disconnects.load(), 1u);
}

TEST_F(ServerFixture, ActiveClientsAreNeverEvicted) {
  start(2, 60s);
  auto a = greeted();
  auto b = greeted();
  ASSERT_EQ(a->request(R"({"id":1,"op":"ping"})").at("ok"), true);
  ASSERT_EQ(b->request(R"({"id":1,"op":"ping"})").at("ok"), true);
  Conn third(path_);
  const std::string refused = third.line();
  EXPECT_NE(refused.find("\"busy\""), std::string::npos) << refused;
  EXPECT_EQ(a->request(R"({"id":2,"op":"ping"})").at("ok"), true);
  EXPECT_EQ(b->request(R"({"id":2,"op":"ping"})").at("ok"), true);
  EXPECT_EQ(server_->stats().refused.load(), 1u);
}

TEST_F(ServerFixture, AConnectionWithoutARequestIsClosedAfterTheIdleTimeout) {
  start(4, 300ms);
  auto idle = greeted();
  auto active = greeted();
  ASSERT_EQ(active->request(R"({"id":1,"op":"ping"})").at("ok"), true);
  const std::string closing = idle->line(3000ms);
  EXPECT_NE(closing.find("\"idle_timeout\""), std::string::npos) << closing;
  EXPECT_EQ(idle->line(), "<eof>");
  // the active one stays, however long it waits between requests
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(active->request(R"({"id":2,"op":"ping"})").at("ok"), true);
}

/// The next event line of a client (skipping nothing else: no requests in flight).
json next_event(Conn& c) {
  const std::string l = c.line();
  return l.empty() || l == "<eof>" ? json{{"no_event", l}} : json::parse(l);
}

TEST_F(ServerFixture, AReconnectingClientGetsTheEventsItMissed) {
  start(4, 10s);
  auto live = greeted();
  ASSERT_EQ(live->request(R"({"id":1,"op":"subscribe","topics":["persons"]})").at("ok"), true);
  publish(1, 3);
  for (int seq = 1; seq <= 3; ++seq) EXPECT_EQ(next_event(*live).at("seq"), seq);
  // a client that saw seq 1 before it reconnected asks for the rest
  auto back = greeted();
  const json r = back->request(R"({"id":2,"op":"subscribe","topics":["persons"],"since":1})");
  ASSERT_EQ(r.at("ok"), true) << r;
  EXPECT_EQ(r.at("result").at("complete"), true);
  EXPECT_EQ(r.at("result").at("replayed"), 2);
  EXPECT_EQ(r.at("result").at("last_seq"), 3);
  EXPECT_EQ(r.at("result").at("run"), server_->run_id());
  EXPECT_EQ(next_event(*back).at("seq"), 2);
  const json third = next_event(*back);
  EXPECT_EQ(third.at("seq"), 3);
  EXPECT_EQ(third.at("id"), 3);
  // and then the live stream goes on
  publish(4, 1);
  EXPECT_EQ(next_event(*back).at("seq"), 4);
  EXPECT_EQ(server_->stats().replayed.load(), 2u);
}

TEST_F(ServerFixture, AClientIsToldWhenTheHistoryNoLongerReachesBack) {
  start(4, 10s, /*history=*/4);
  auto live = greeted();
  ASSERT_EQ(live->request(R"({"id":1,"op":"subscribe"})").at("ok"), true);
  publish(1, 8);
  for (int seq = 1; seq <= 8; ++seq) ASSERT_EQ(next_event(*live).at("seq"), seq);
  auto back = greeted();
  const json r = back->request(R"({"id":2,"op":"subscribe","since":2})").at("result");
  EXPECT_EQ(r.at("complete"), false);
  EXPECT_EQ(r.at("lost"), json::parse("[3,4]"));  // 5..8 are still kept
  EXPECT_EQ(r.at("oldest_kept_seq"), 5);
  EXPECT_EQ(r.at("replayed"), 4);
  EXPECT_EQ(next_event(*back).at("seq"), 5);
  // a seq from another run (the daemon restarted) is never "complete"
  auto other = greeted();
  EXPECT_EQ(other->request(R"({"id":3,"op":"subscribe","since":99})").at("result").at("complete"), false);
  EXPECT_EQ(other->request(R"({"id":4,"op":"subscribe","since":-1})").at("error").at("code"), "bad_args");
}

TEST_F(ServerFixture, ASlowClientsDisconnectionIsAnEventTheOthersSee) {
  start(4, 10s, 1024, /*buffer_bytes=*/4096);
  auto watcher = greeted();
  ASSERT_EQ(watcher->request(R"({"id":1,"op":"subscribe","topics":["faults"]})").at("ok"), true);
  Conn slow(path_);  // subscribes to everything and never reads
  slow.send_line(R"({"id":1,"op":"subscribe"})");
  std::this_thread::sleep_for(100ms);
  for (int burst = 0; burst < 200 && server_->stats().slow_disconnects.load() == 0; ++burst) {
    publish(static_cast<std::uint32_t>(burst * 100), 100);  // the kernel's socket buffer fills first
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(server_->stats().slow_disconnects.load(), 1u);
  const json e = next_event(*watcher);
  EXPECT_EQ(e.at("event"), "client_dropped") << e;
  EXPECT_NE(e.at("reason").get<std::string>().find("not reading"), std::string::npos);
  EXPECT_GT(e.at("seq").get<std::uint64_t>(), 0u);  // numbered like every event
}

}  // namespace
}  // namespace att::daemon
