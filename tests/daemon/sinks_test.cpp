// The sink seam (daemon/sinks/sink.hpp), in process: a probe sink added through
// Options::extra_sinks gets its own thread, the events and tracks of the running daemon
// on simulated hardware, and the socket's operations through the request channel; the
// daemon lists it in status and in its wiring.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "daemon/daemon.hpp"
#include "daemon/log.hpp"
#include "daemon/sinks/sink.hpp"

namespace {

using namespace att::daemon;
using json = nlohmann::json;

struct Seen {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<std::uint64_t> seqs;
  std::size_t max_tracks = 0;
  std::vector<std::string> replies;
  int loops = 0;
  bool attached = false, closed = false;
  std::string run_id;
};

class ProbeSink : public Sink {
 public:
  explicit ProbeSink(Seen& seen) : seen_(seen) {}
  const char* name() const override { return "record"; }
  Topics consumes() const override { return topics({Topic::kEvents, Topic::kTracks}); }
  void attach(SinkPort& port, const SinkContext& ctx) override {
    port_ = &port;
    ctx_ = ctx;
    std::lock_guard<std::mutex> l(seen_.mu);
    seen_.attached = true;
    seen_.run_id = ctx.run_id;
  }
  void run(const std::atomic<bool>& stop, LoopStats& ls) override {
    while (!stop.load()) {
      ls.beat(att::hal::Clock::now());
      port_->bell().wait(std::chrono::milliseconds(100));
      std::lock_guard<std::mutex> l(seen_.mu);
      port_->drain_events([this](const Event& e) { seen_.seqs.push_back(e.seq); });
      if (port_->tracks()->update()) seen_.max_tracks = std::max(seen_.max_tracks, port_->tracks()->read().size());
      ++seen_.loops;
      seen_.cv.notify_all();
    }
  }
  void close() override {
    std::lock_guard<std::mutex> l(seen_.mu);
    seen_.closed = true;
  }
  json status() const override { return {{"probe", true}}; }
  void ask(const std::string& line) {
    ASSERT_TRUE(ctx_.requests->submit(line, [this](std::string r) {
      std::lock_guard<std::mutex> l(seen_.mu);
      seen_.replies.push_back(std::move(r));
      seen_.cv.notify_all();
    }));
  }

 private:
  Seen& seen_;
  SinkPort* port_ = nullptr;
  SinkContext ctx_;
};

TEST(Sinks, AnExtraSinkGetsEventsTracksAndTheSocketsOperations) {
  init_logging("warn");
  Seen seen;
  ProbeSink* probe = nullptr;
  Options o;
  o.fake = true;
  o.print_events = 0;
  o.socket_path = "/tmp/att-sinks-test-" + std::to_string(::getpid()) + ".sock";
  o.extra_sinks.push_back([&]() -> std::unique_ptr<Sink> {
    auto p = std::make_unique<ProbeSink>(seen);
    probe = p.get();
    return p;
  });
  Daemon d(o);
  ASSERT_NE(probe, nullptr);
  bool wired = false;
  for (const auto& e : d.wiring()) wired = wired || (e.from == "output" && e.to == "record" && e.primitive == "events");
  EXPECT_TRUE(wired) << "the probe's edges are in --print-wiring";
  d.start();
  {
    std::unique_lock<std::mutex> l(seen.mu);
    EXPECT_TRUE(seen.attached);
    EXPECT_FALSE(seen.run_id.empty());
    // the demo scenario brings a person into view within a few seconds
    EXPECT_TRUE(seen.cv.wait_for(l, std::chrono::seconds(20), [&] { return seen.max_tracks > 0 && !seen.seqs.empty(); }))
        << "tracks " << seen.max_tracks << ", events " << seen.seqs.size();
    for (std::size_t i = 1; i < seen.seqs.size(); ++i) EXPECT_LT(seen.seqs[i - 1], seen.seqs[i]);
  }
  probe->ask(R"({"id":1,"op":"status"})");
  probe->ask(R"({"id":2,"op":"subscribe"})");
  probe->ask(R"({"id":3,"op":"get","key":"gaze.weights"})");
  probe->ask("not json");
  {
    std::unique_lock<std::mutex> l(seen.mu);
    ASSERT_TRUE(seen.cv.wait_for(l, std::chrono::seconds(5), [&] { return seen.replies.size() == 4; }));
    const json status = json::parse(seen.replies[0]);
    ASSERT_TRUE(status["ok"].get<bool>()) << seen.replies[0];
    bool listed = false;
    for (const auto& s : status["result"]["sinks"]) {
      if (s["name"] == "record") {
        listed = true;
        EXPECT_EQ(s["state"], json({{"probe", true}}));
        EXPECT_GT(s["topics"]["events"]["published"].get<std::uint64_t>(), 0u);
      }
    }
    EXPECT_TRUE(listed) << seen.replies[0];
    const json sub = json::parse(seen.replies[1]);
    EXPECT_FALSE(sub["ok"].get<bool>());
    EXPECT_EQ(sub["id"], 2);
    const json get = json::parse(seen.replies[2]);
    EXPECT_TRUE(get["ok"].get<bool>()) << seen.replies[2];
    const json bad = json::parse(seen.replies[3]);
    EXPECT_EQ(bad["error"]["code"], "parse_error") << seen.replies[3];
  }
  d.stop();
  std::lock_guard<std::mutex> l(seen.mu);
  EXPECT_TRUE(seen.closed);
  EXPECT_GT(seen.loops, 0);
}

TEST(Sinks, AFullRequestChannelRefusesAtOnce) {
  RequestChannel ch(2);
  int replies = 0;
  auto reply = [&replies](std::string) { ++replies; };
  EXPECT_TRUE(ch.submit("a", reply));
  EXPECT_TRUE(ch.submit("b", reply));
  EXPECT_FALSE(ch.submit("c", reply));
  EXPECT_EQ(ch.refused(), 1u);
  std::vector<std::string> order;
  ch.drain([&](RequestChannel::Request& r) {
    order.push_back(r.line);
    r.reply("ok");
  });
  EXPECT_EQ(order, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(replies, 2);
  EXPECT_TRUE(ch.submit("d", reply));
}

}  // namespace
