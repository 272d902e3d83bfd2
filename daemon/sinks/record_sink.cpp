// The record sink (daemon/sinks/record.hpp): one Recording at a time on the sink's own
// thread, the socket ops record_start / record_stop, status and the fault event.
#include <spdlog/spdlog.h>

#include <future>
#include <mutex>
#include <optional>

#include "daemon/daemon.hpp"
#include "daemon/server.hpp"
#include "daemon/settings.hpp"
#include "daemon/sinks/record.hpp"
#include "daemon/sinks/sink.hpp"

namespace att::daemon {
namespace {

using json = nlohmann::json;

// The front sample of one sink queue, for merging the queues by stamp.
template <class T>
struct Head {
  SampleQueue<T>* q = nullptr;
  T* cur = nullptr;
  void next() {
    if (!q) return;
    if (cur) q->release();
    cur = q->pop();
  }
  hal::Time stamp() const { return cur ? cur->header.stamp : hal::Time::max(); }
};

class RecordSink final : public Sink {
 public:
  RecordSink(const Settings& s, const Options& o) : params_(s.record), info_(recording_info(s)) {
    start_path_ = o.record_path.empty() ? params_.path : o.record_path;
    info_.mode = o.fake ? "fake" : !o.replay_path.empty() ? "replay" : "config";
  }
  const char* name() const override { return "record"; }
  Topics consumes() const override {
    return topics({Topic::kEvents, Topic::kTracks, Topic::kScanLow, Topic::kScanHigh, Topic::kTof, Topic::kColour,
                   Topic::kOdometryAll, Topic::kJointsAll});
  }
  std::size_t sample_depth() const override { return static_cast<std::size_t>(params_.queue_depth); }
  void attach(SinkPort& port, const SinkContext& ctx) override {
    port_ = &port;
    ctx_ = ctx;
    info_.run_id = ctx.run_id;
    info_.origin = ctx.origin;
  }

  void run(const std::atomic<bool>& stop, LoopStats& ls) override {
    if (!start_path_.empty()) open(start_path_);
    publish_status();
    while (!stop.load(std::memory_order_relaxed)) {
      ls.beat(hal::Clock::now());
      port_->bell().wait(std::chrono::milliseconds(100));
      const hal::Time t0 = hal::Clock::now();
      commands();
      drain();
      diagnostics();
      if (rec_) rec_->flush();
      check_failure();
      publish_status();
      ls.loop_done(hal::Clock::now() - t0);
    }
    drain();
    finish_recording();
    publish_status();
  }

  json status() const override {
    std::lock_guard<std::mutex> l(status_mu_);
    return status_;
  }

  std::vector<SinkOp> ops() override {
    return {{"record_start", [this](const json& req) { return command(Cmd::kStart, req); }},
            {"record_stop", [this](const json& req) { return command(Cmd::kStop, req); }}};
  }

 private:
  struct Cmd {
    enum What { kStart, kStop } what;
    std::string path;
    std::promise<json> done;
  };

  // Server thread: hands the op to the sink thread and waits for its answer.
  json command(Cmd::What what, const json& req) {
    auto c = std::make_shared<Cmd>();
    c->what = what;
    if (what == Cmd::kStart) {
      if (req.contains("path") && !req["path"].is_string()) throw ApiError("bad_args", "'path' must be a string");
      c->path = req.value("path", params_.path);
      if (c->path.empty())
        throw ApiError("bad_args", "record_start needs a 'path' (no record.path in the config)");
    }
    std::future<json> f = c->done.get_future();
    {
      std::lock_guard<std::mutex> l(cmd_mu_);
      cmds_.push_back(c);
    }
    port_->bell().ring();
    if (f.wait_for(std::chrono::seconds(5)) != std::future_status::ready)
      throw ApiError("timeout", "the record sink did not answer within 5 s (a blocked disk?)");
    return f.get();  // rethrows the sink's ApiError
  }

  void commands() {
    std::vector<std::shared_ptr<Cmd>> batch;
    {
      std::lock_guard<std::mutex> l(cmd_mu_);
      batch.swap(cmds_);
    }
    for (auto& c : batch) {
      try {
        if (c->what == Cmd::kStart) {
          if (rec_ && !rec_->failed())
            throw ApiError("busy", "already recording to " + rec_->path() + " (record_stop first)");
          finish_recording();
          if (!open(c->path)) throw ApiError("io_error", last_->value("reason", std::string("cannot open")));
          c->done.set_value(rec_->status());
        } else {
          if (!rec_) throw ApiError("not_recording", "no recording is running");
          finish_recording();
          c->done.set_value(*last_);
        }
      } catch (...) {
        c->done.set_exception(std::current_exception());
      }
    }
  }

  bool open(const std::string& path) {
    try {
      rec_ = std::make_unique<Recording>(path, params_, info_);
      fault_sent_ = false;
      spdlog::info("record: recording into {}", path);
      return true;
    } catch (const std::exception& e) {
      last_ = json{{"path", path}, {"state", "failed"}, {"reason", e.what()}, {"messages", 0}, {"lost", 0}, {"bytes", 0}};
      spdlog::error("record: cannot record into {}: {}", path, e.what());
      fault(std::string("cannot record into ") + path + ": " + e.what());
      return false;
    }
  }

  void finish_recording() {
    if (!rec_) return;
    rec_->close();
    check_failure();
    last_ = rec_->status();
    spdlog::info("record: {} closed: {} messages, {} bytes, {} lost", rec_->path(), rec_->written(), rec_->bytes(),
                 rec_->lost());
    rec_.reset();
    ++finished_;
  }

  void fault(const std::string& why) {
    if (!ctx_.events) return;
    Event e;
    e.kind = EventKind::kDriverFault;
    e.stamp = hal::Clock::now();
    e.name.set("record");
    e.detail.set(why);
    ctx_.events->publish(e);
  }

  void check_failure() {
    if (rec_ && rec_->failed() && !fault_sent_) {
      fault_sent_ = true;
      fault(rec_->error());
    }
  }

  // Every pending sample, merged by stamp across the queues, then the events and the
  // newest tracks. Not recording: everything is taken and discarded.
  void drain() {
    Head<hal::LaserScan> low{port_->scans(Topic::kScanLow)}, high{port_->scans(Topic::kScanHigh)};
    Head<hal::TofFrame> tof{port_->tof()};
    Head<hal::ColourImage> col{port_->colour()};
    Head<hal::Odometry> odo{port_->odometry_samples()};
    Head<hal::JointStates> jnt{port_->joint_samples()};
    low.next(), high.next(), tof.next(), col.next(), odo.next(), jnt.next();
    for (int n = 0; n < 1024; ++n) {
      const hal::Time t[6] = {low.stamp(), high.stamp(), tof.stamp(), col.stamp(), odo.stamp(), jnt.stamp()};
      int k = 0;
      for (int i = 1; i < 6; ++i)
        if (t[i] < t[k]) k = i;
      if (t[k] == hal::Time::max()) break;
      Recording* r = rec_.get();
      switch (k) {
        case 0: if (r) r->scan(false, *low.cur); low.next(); break;
        case 1: if (r) r->scan(true, *high.cur); high.next(); break;
        case 2: if (r) r->tof(*tof.cur); tof.next(); break;
        case 3: if (r) r->colour(*col.cur); col.next(); break;
        case 4: if (r) r->odometry(*odo.cur); odo.next(); break;
        default: if (r) r->joints(*jnt.cur); jnt.next(); break;
      }
    }
    for (auto* h : {&low, &high}) if (h->cur) h->q->release();
    if (tof.cur) tof.q->release();
    if (col.cur) col.q->release();
    if (odo.cur) odo.q->release();
    if (jnt.cur) jnt.q->release();
    port_->drain_events([this](const Event& e) {
      if (rec_) rec_->event(e);
    });
    if (auto* t = port_->tracks(); t && t->update() && rec_) rec_->tracks(t->read());
  }

  // /diagnostics: `status` once a second while recording (asked through the request
  // channel; the server thread answers, the reply is written on this thread)
  void diagnostics() {
    std::string reply;
    {
      std::lock_guard<std::mutex> l(diag_mu_);
      reply.swap(diag_reply_);
    }
    const hal::Time now = hal::Clock::now();
    if (rec_ && !reply.empty()) {
      const auto j = json::parse(reply, nullptr, false);
      if (!j.is_discarded() && j.value("ok", false)) rec_->diagnostics(j["result"], now);
    }
    if (!rec_ || !ctx_.requests || now < next_diag_) return;
    next_diag_ = now + std::chrono::seconds(1);
    ctx_.requests->submit(R"({"id":"record","op":"status"})", [this](std::string r) {
      std::lock_guard<std::mutex> l(diag_mu_);
      diag_reply_ = std::move(r);
    });
  }

  void publish_status() {
    json s;
    if (rec_) {
      s = rec_->status();
    } else {
      s = {{"state", "idle"}};
      if (last_) s["last"] = *last_;
    }
    s["recordings"] = finished_ + (rec_ ? 1 : 0);
    std::lock_guard<std::mutex> l(status_mu_);
    status_ = std::move(s);
  }

  RecordParams params_;
  RecordingInfo info_;
  std::string start_path_;
  SinkPort* port_ = nullptr;
  SinkContext ctx_;
  std::unique_ptr<Recording> rec_;
  std::optional<json> last_;
  bool fault_sent_ = false;
  std::uint64_t finished_ = 0;
  std::mutex cmd_mu_;
  std::vector<std::shared_ptr<Cmd>> cmds_;
  mutable std::mutex status_mu_;
  json status_ = {{"state", "idle"}};
  std::mutex diag_mu_;
  std::string diag_reply_;
  hal::Time next_diag_{};
};

}  // namespace

std::unique_ptr<Sink> make_record_sink(const Settings& s, const Options& o) {
  if (!s.record.enabled && s.record.path.empty() && o.record_path.empty()) return nullptr;
  return std::make_unique<RecordSink>(s, o);
}

}  // namespace att::daemon
