// The Foxglove WebSocket server (docs/liveview.md). The only translation unit that
// includes Boost.Beast (it compiles slowly): what is sent is made in foxglove_feed.*
// (with scene.*), the protocol's frames and rules are in foxglove_protocol.* and a
// client's state and requests in foxglove_client.*.
//
// One thread (the sink's "foxglove" row) runs one io_context: the listening socket, every
// client session, the output stream's doorbell (an async wait on its eventfd, so a sample
// is sent as soon as it is published), a 20 ms tick for the latest-value topics (tracks,
// odometry, joints) and the replies of the command server (posted back to this thread).
// Nothing here blocks a producer: the output stream's edges drop and count, each client
// has a bounded queue (ClientQueue) and a client that stops reading is disconnected.
#include "daemon/sinks/foxglove_sink.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <map>
#include <mutex>

#include "daemon/sinks/foxglove_client.hpp"

namespace att::daemon {

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using json = nlohmann::json;
using namespace foxglove;

class FoxgloveSink;

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket s, FoxgloveSink& owner, std::uint64_t id, const FoxgloveParams& p)
      : ws_(std::move(s)), owner_(owner), id_(id),
        q_(static_cast<std::size_t>(p.client_queue_messages), static_cast<std::size_t>(p.client_queue_kib) * 1024,
           static_cast<std::size_t>(p.client_hard_limit_kib) * 1024) {
    ws_.read_message_max(static_cast<std::size_t>(p.max_incoming_kib) * 1024);
    ws_.auto_fragment(false);  // one frame per message (a cloud is ~400 kB, not 100 frames of 4 kB)
  }
  void start();
  /// Queues a frame; closes the connection when the client is over its hard limit.
  void send(Outgoing m);
  void send_json(const json& j) {
    Outgoing m;
    m.payload = text_payload(j);
    send(std::move(m));
  }
  /// A message on channel c to every subscription of this client to it.
  void send_message(Ch c, const std::shared_ptr<const Bytes>& payload, std::uint64_t log_ns, std::int64_t stamp_ns);
  bool subscribed(Ch c) const { return client_.subscribed(c); }
  bool open() const { return open_ && !closing_; }
  void close(const std::string& why, bool slow, bool bad = false);
  std::uint64_t id() const { return id_; }
  /// Sends to this client while it is connected (for replies that come later).
  ClientOps::Send sender() {
    return [w = weak_from_this()](const json& j) {
      if (auto s = w.lock(); s && s->open()) s->send_json(j);
    };
  }
  const std::set<std::string>& param_subscriptions() const { return client_.param_subscriptions(); }
  const ClientQueue& queue() const { return q_; }

 private:
  void on_request(beast::error_code ec);
  void reject(const std::string& why);
  void read();
  void on_read(beast::error_code ec);
  ClientState::Hooks hooks();
  void write_next();

  websocket::stream<beast::tcp_stream> ws_;
  FoxgloveSink& owner_;
  std::uint64_t id_;
  beast::flat_buffer rbuf_;
  http::request<http::string_body> req_;
  std::shared_ptr<http::response<http::string_body>> res_;
  ClientQueue q_;
  Outgoing current_;
  bool open_ = false, closing_ = false;
  ClientState client_;
};

class FoxgloveSink : public Sink {
 public:
  FoxgloveSink(const hal::RobotGeometry& g, const FoxgloveParams& p, bool fake) : p_(p), fake_(fake), feed_(g, p, fake) {}
  const char* name() const override { return "foxglove"; }
  Topics consumes() const override {
    Topics t = topics({Topic::kEvents, Topic::kTracks, Topic::kOdometry, Topic::kJoints, Topic::kScanLow, Topic::kScanHigh});
    if (p_.cloud_rate_hz > 0) t.set(static_cast<std::size_t>(Topic::kTof));
    if (p_.image_rate_hz > 0) t.set(static_cast<std::size_t>(Topic::kColour));
    return t;
  }
  void attach(SinkPort& port, const SinkContext& ctx) override;
  void run(const std::atomic<bool>& stop, LoopStats& ls) override;
  void close() override {}
  json status() const override {
    std::lock_guard<std::mutex> l(status_mu_);
    return status_;
  }

  // ---- for the sessions (sink thread) ----
  void on_open(const std::shared_ptr<Session>& s) {
    s->send_json(server_info(session_id_, fake_));
    s->send_json(advertise_all());
  }
  void on_closed(std::uint64_t id, bool slow, bool bad) {
    sessions_.erase(id);
    if (slow) ++closed_slow_;
    if (bad) ++closed_bad_;
  }
  void count_sent(std::size_t bytes) {
    ++frames_sent_;
    bytes_sent_ += bytes;
  }
  void latency(std::uint8_t channel, std::int64_t stamp_ns) {
    if (stamp_ns == 0 || channel == 0 || channel > kChannels) return;
    const double ms = 1e-6 * static_cast<double>(hal::Clock::now().time_since_epoch().count() - stamp_ns);
    latency_[channel].add(static_cast<float>(ms));
  }
  /// A socket request whose reply comes back on this thread; false if the channel is full.
  bool request(const std::string& line, std::function<void(json)> on_reply);
  ClientOps& client_ops() { return ops_; }
  void publish_parameter_updates(const json& values);
  void count_publish() { ++publishes_; }

 private:
  void accept();
  void wait_bell();
  void on_bell();
  void tick();
  bool any(Ch c) const {
    for (const auto& [id, s] : sessions_)
      if (s->subscribed(c)) return true;
    return false;
  }
  void broadcast_payload(Ch c, const std::shared_ptr<const Bytes>& payload, hal::Time stamp, bool latency);
  std::uint64_t log_ns(hal::Time t) const { return feed_.log_ns(t); }
  void update_status();

  FoxgloveParams p_;
  bool fake_;
  SinkPort* port_ = nullptr;
  LoopStats* ls_ = nullptr;
  SinkContext ctx_;
  std::string session_id_;
  Feed feed_;
  net::io_context ioc_{1};
  std::unique_ptr<tcp::acceptor> acceptor_;
  std::unique_ptr<net::posix::stream_descriptor> bell_;
  std::unique_ptr<net::steady_timer> timer_;
  std::map<std::uint64_t, std::shared_ptr<Session>> sessions_;
  std::uint64_t next_session_ = 1;
  int port_number_ = 0;
  // rate limits
  hal::Time next_diag_{}, next_params_{}, next_time_{}, next_status_{};
  ClientOps ops_{[this](const std::string& l, std::function<void(json)> f) { return request(l, std::move(f)); }};
  // counters (sink thread; copied into status_)
  std::uint64_t connections_ = 0, refused_ = 0, closed_slow_ = 0, closed_bad_ = 0, frames_sent_ = 0, bytes_sent_ = 0,
                requests_refused_ = 0, publishes_ = 0;
  std::array<LatencyRing, kChannels + 1> latency_{};
  mutable std::mutex status_mu_;
  json status_ = json::object();
};

// ------------------------------------------------------------------ Session ----

void Session::start() {
  beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(5));
  http::async_read(ws_.next_layer(), rbuf_, req_,
                   [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
}

void Session::reject(const std::string& why) {
  res_ = std::make_shared<http::response<http::string_body>>(http::status::bad_request, req_.version());
  res_->set(http::field::server, "attentiond");
  res_->set(http::field::content_type, "text/plain");
  res_->body() = "attentiond: " + why + "\n";
  res_->prepare_payload();
  res_->keep_alive(false);
  http::async_write(ws_.next_layer(), *res_, [self = shared_from_this(), why](beast::error_code, std::size_t) {
    self->close(why, false);
  });
}

void Session::on_request(beast::error_code ec) {
  if (ec) return close(std::string("no WebSocket request: ") + ec.message(), false);
  if (!websocket::is_upgrade(req_)) return reject("this port speaks the Foxglove WebSocket protocol (foxglove.websocket.v1) only");
  const std::string protos(req_[http::field::sec_websocket_protocol]);
  if (protos.find(kSubprotocol) == std::string::npos)
    return reject(std::string("the WebSocket subprotocol ") + kSubprotocol + " is required");
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout t = websocket::stream_base::timeout::suggested(beast::role_type::server);
  t.handshake_timeout = std::chrono::seconds(5);
  ws_.set_option(t);
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
    res.set(http::field::sec_websocket_protocol, kSubprotocol);
    res.set(http::field::server, "attentiond");
  }));
  ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec2) {
    if (ec2) return self->close(std::string("handshake failed: ") + ec2.message(), false, true);
    self->open_ = true;
    self->owner_.on_open(self);
    self->read();
  });
}

void Session::read() {
  ws_.async_read(rbuf_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void Session::on_read(beast::error_code ec) {
  if (ec) {
    // a clean close or a vanished peer is not bad input; a protocol error or a message
    // over max_incoming_kib is
    const bool bad = ec != websocket::error::closed && ec != net::error::eof && ec != net::error::operation_aborted &&
                     ec != net::error::connection_reset && ec != beast::error::timeout;
    return close("read: " + ec.message(), false, bad);
  }
  const auto data = rbuf_.data();
  const auto* p = static_cast<const std::uint8_t*>(data.data());
  if (ws_.got_text()) client_.on_text(std::string(reinterpret_cast<const char*>(p), data.size()), hooks());
  else client_.on_binary(p, data.size(), hooks());
  rbuf_.consume(rbuf_.size());
  if (!closing_) read();
}

ClientState::Hooks Session::hooks() {
  return {owner_.client_ops(), sender(), [o = &owner_](const json& all) { o->publish_parameter_updates(all); },
          [o = &owner_] { o->count_publish(); }};
}

void Session::send(Outgoing m) {
  if (closing_ || !open_) return;
  if (!q_.push(std::move(m))) {
    return close("not reading: " + std::to_string(q_.bytes() / 1024) + " KiB queued", true);
  }
  write_next();
}

void Session::send_message(Ch c, const std::shared_ptr<const Bytes>& payload, std::uint64_t log_ns, std::int64_t stamp_ns) {
  const ChannelDef* d = channel(static_cast<std::uint32_t>(c));
  for (std::uint32_t sid : client_.subscriptions(c)) {
    Outgoing m;
    m.binary = true;
    m.big = d->big;
    m.header = message_header(sid, log_ns);
    m.header_len = m.header.size();
    m.payload = payload;
    m.stamp_ns = stamp_ns;
    m.channel = static_cast<std::uint8_t>(c);
    send(std::move(m));
    if (closing_) return;
  }
}

void Session::write_next() {
  if (closing_ || !q_.ready()) return;
  current_ = q_.take();
  ws_.binary(current_.binary);
  const std::array<net::const_buffer, 2> bufs{net::buffer(current_.header.data(), current_.header_len),
                                              net::buffer(current_.payload->data(), current_.payload->size())};
  ws_.async_write(bufs, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
    self->q_.done();
    if (ec) return self->close("write: " + ec.message(), false);
    self->owner_.count_sent(n);
    self->owner_.latency(self->current_.channel, self->current_.stamp_ns);
    self->current_.payload.reset();
    self->write_next();
  });
}

void Session::close(const std::string& why, bool slow, bool bad) {
  if (closing_) return;
  closing_ = true;
  if (open_) spdlog::info("foxglove: client {} closed: {}", id_, why);
  beast::error_code ec;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
  beast::get_lowest_layer(ws_).socket().close(ec);
  owner_.on_closed(id_, slow, bad);
}

// ------------------------------------------------------------- FoxgloveSink ----

void FoxgloveSink::attach(SinkPort& port, const SinkContext& ctx) {
  port_ = &port;
  ctx_ = ctx;
  session_id_ = ctx.run_id;
  feed_.attach(port, ctx.origin);
  beast::error_code ec;
  const auto addr = net::ip::make_address(p_.address, ec);
  if (ec) throw std::runtime_error("foxglove: bad address '" + p_.address + "'");
  acceptor_ = std::make_unique<tcp::acceptor>(ioc_);
  const tcp::endpoint ep(addr, static_cast<unsigned short>(p_.port));
  acceptor_->open(ep.protocol(), ec);
  if (!ec) acceptor_->set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_->bind(ep, ec);
  if (!ec) acceptor_->listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("foxglove: cannot listen on " + p_.address + ":" + std::to_string(p_.port) + ": " + ec.message());
  port_number_ = acceptor_->local_endpoint().port();
  bell_ = std::make_unique<net::posix::stream_descriptor>(ioc_, ::dup(port.bell().fd()));
  timer_ = std::make_unique<net::steady_timer>(ioc_);
  spdlog::info("foxglove: live view on ws://{}:{} (session {})", p_.address, port_number_, session_id_);
  update_status();
}

void FoxgloveSink::accept() {
  acceptor_->async_accept([this](beast::error_code ec, tcp::socket s) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      ++connections_;
      if (sessions_.size() >= static_cast<std::size_t>(p_.max_clients)) {
        ++refused_;
        beast::error_code e2;
        s.close(e2);
      } else {
        // no Nagle: a small frame (a scan, TF) after a large one (a cloud) must not wait
        // for the client's delayed ACK (~40 ms)
        beast::error_code e3;
        s.set_option(tcp::no_delay(true), e3);
        const std::uint64_t id = next_session_++;
        auto sess = std::make_shared<Session>(std::move(s), *this, id, p_);
        sessions_[id] = sess;
        sess->start();
      }
    }
    accept();
  });
}

void FoxgloveSink::wait_bell() {
  bell_->async_wait(net::posix::stream_descriptor::wait_read, [this](beast::error_code ec) {
    if (ec) return;
    std::uint64_t v = 0;
    [[maybe_unused]] auto n = ::read(bell_->native_handle(), &v, sizeof v);
    const hal::Time t0 = hal::Clock::now();
    on_bell();
    if (ls_) ls_->loop_done(hal::Clock::now() - t0);
    wait_bell();
  });
}

void FoxgloveSink::broadcast_payload(Ch c, const std::shared_ptr<const Bytes>& payload, hal::Time stamp, bool with_latency) {
  const std::uint64_t ln = log_ns(stamp);
  const std::int64_t sn = with_latency ? stamp.time_since_epoch().count() : 0;
  // a session may close (and leave the map) while it is sent to
  std::vector<std::shared_ptr<Session>> list;
  for (auto& [id, s] : sessions_) list.push_back(s);
  for (auto& s : list)
    if (s->open()) s->send_message(c, payload, ln, sn);
}

void FoxgloveSink::on_bell() {
  feed_.on_bell([this](Ch c) { return any(c); },
                [this](Ch c, const std::shared_ptr<const Bytes>& m, hal::Time t, bool l) { broadcast_payload(c, m, t, l); });
}

void FoxgloveSink::tick() {
  const hal::Time now = hal::Clock::now();
  feed_.tick(now, [this](Ch c) { return any(c); },
             [this](Ch c, const std::shared_ptr<const Bytes>& m, hal::Time t, bool l) { broadcast_payload(c, m, t, l); });
  if (now >= next_time_) {
    next_time_ = now + std::chrono::milliseconds(50);
    const auto tf = time_frame(log_ns(now));
    auto payload = std::make_shared<const Bytes>(tf.begin(), tf.end());
    std::vector<std::shared_ptr<Session>> list;
    for (auto& [id, s] : sessions_) list.push_back(s);
    for (auto& s : list) {
      if (!s->open()) continue;
      Outgoing m;
      m.binary = true;
      m.big = true;  // a newer one follows: droppable
      m.payload = payload;
      s->send(std::move(m));
    }
  }
  if (now >= next_diag_ && any(Ch::kDiagnostics)) {
    next_diag_ = now + hal::from_seconds(1.0 / p_.diagnostics_rate_hz);
    request(R"({"op":"status"})", [this](json r) {
      if (!r.value("ok", false)) return;
      const hal::Time t = hal::Clock::now();
      broadcast_payload(Ch::kDiagnostics, diagnostics_payload(r["result"], log_ns(t)), t, false);
    });
  }
  if (now >= next_params_) {
    next_params_ = now + std::chrono::seconds(1);
    bool wanted = false;
    for (const auto& [id, s] : sessions_) wanted = wanted || !s->param_subscriptions().empty();
    if (wanted) {
      request(R"({"op":"get"})", [this](json r) {
        if (r.value("ok", false)) publish_parameter_updates(parameters_from_get(r["result"], {}));
      });
    }
  }
  if (now >= next_status_) {
    next_status_ = now + std::chrono::milliseconds(500);
    update_status();
  }
}

bool FoxgloveSink::request(const std::string& line, std::function<void(json)> on_reply) {
  if (!ctx_.requests) return false;
  const bool ok = ctx_.requests->submit(line, [this, f = std::move(on_reply)](std::string reply) {
    net::post(ioc_, [f, reply = std::move(reply)] {
      json j = json::parse(reply, nullptr, false);
      if (j.is_discarded()) j = json{{"ok", false}, {"error", {{"message", "unparsable reply"}}}};
      f(std::move(j));
    });
  });
  if (!ok) ++requests_refused_;
  return ok;
}

void FoxgloveSink::publish_parameter_updates(const json& values) {
  // every subscriber gets the parameters it asked for whose value changed
  const json changed = ops_.changed(values);
  if (changed.empty()) return;
  for (auto& [id, s] : sessions_) {
    json mine = json::array();
    for (const auto& p : changed)
      if (s->param_subscriptions().count(p["name"].get<std::string>())) mine.push_back(p);
    if (!mine.empty() && s->open()) s->send_json(json{{"op", "parameterValues"}, {"parameters", mine}});
  }
}

void FoxgloveSink::update_status() {
  json clients = json::array();
  std::uint64_t dropped = 0;
  for (const auto& [id, s] : sessions_) {
    dropped += s->queue().dropped();
    clients.push_back({{"id", id}, {"queued", s->queue().size()}, {"queued_kib", s->queue().bytes() / 1024},
                       {"dropped", s->queue().dropped()}});
  }
  json lat = json::object();
  for (const auto& c : channels()) {
    const auto& r = latency_[static_cast<std::size_t>(c.id)];
    if (r.n) lat[c.topic] = r.summary();
  }
  // the steady-clock time (ns) of log time 0: a client on this machine computes a
  // sample's age from a message's log time with it (bench_liveview)
  const std::int64_t zero = feed_.log_time_zero_steady_ns();
  json st{{"address", p_.address}, {"port", port_number_}, {"session_id", session_id_}, {"log_time_zero_steady_ns", zero},
          {"clients", sessions_.size()}, {"connections", connections_}, {"refused", refused_},
          {"closed_slow", closed_slow_}, {"closed_bad_input", closed_bad_}, {"frames_sent", frames_sent_},
          {"bytes_sent", bytes_sent_}, {"dropped_open_clients", dropped}, {"requests_refused", requests_refused_},
          {"look_at_published", publishes_}, {"encode_errors", feed_.encode_errors()}, {"per_client", clients},
          {"latency_to_socket", lat}, {"stamp_to_output", feed_.upstream()}};
  std::lock_guard<std::mutex> l(status_mu_);
  status_ = std::move(st);
}

void FoxgloveSink::run(const std::atomic<bool>& stop, LoopStats& ls) {
  ls_ = &ls;
  accept();
  wait_bell();
  std::function<void()> arm = [&] {
    timer_->expires_after(std::chrono::milliseconds(20));
    timer_->async_wait([&](beast::error_code ec) {
      if (ec) return;
      const hal::Time t0 = hal::Clock::now();
      ls.beat(t0);
      tick();
      ls.loop_done(hal::Clock::now() - t0);
      arm();
    });
  };
  arm();
  while (!stop.load(std::memory_order_relaxed)) {
    ioc_.run_for(std::chrono::milliseconds(50));
    ls.beat(hal::Clock::now());
  }
  // stop: no new clients, every connection closed, pending handlers finish as aborted
  beast::error_code ec;
  acceptor_->close(ec);
  timer_->cancel();
  bell_->cancel(ec);
  std::vector<std::shared_ptr<Session>> list;
  for (auto& [id, s] : sessions_) list.push_back(s);
  for (auto& s : list) s->close("daemon stopping", false);
  ioc_.restart();
  ioc_.run_for(std::chrono::milliseconds(100));
  update_status();
}

}  // namespace

std::unique_ptr<Sink> make_foxglove_sink(const hal::RobotGeometry& geometry, const FoxgloveParams& params, bool fake) {
  return std::make_unique<FoxgloveSink>(geometry, params, fake);
}

}  // namespace att::daemon
