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
  void drain_events(const std::function<void(const Event&)>&) override {}
  hal::Time origin() const override { return {}; }
  std::vector<std::string> ops() const override { return {"echo"}; }
};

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
  void start(int max_clients, hal::Duration idle_timeout) {
    path_ = (std::filesystem::temp_directory_path() / ("att-server-test-" + std::to_string(::getpid()) + ".sock")).string();
    server_ = std::make_unique<CommandServer>(backend_, path_, 0600, std::vector<int>{}, 1 << 16, max_clients, bell_);
    server_->set_idle_timeout(idle_timeout);
    thread_ = std::thread([this] { server_->run(stop_, stats_); });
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

}  // namespace
}  // namespace att::daemon
