#include "daemon/server.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <random>
#include <cstring>
#include <filesystem>
#include <optional>

namespace att::daemon {

struct CommandServer::Client {
  ClientInfo info;
  std::string in;
  std::string out;
  std::size_t out_pos = 0;
  std::bitset<kTopics.size()> topics;
  bool dead = false;
  bool want_write = false;
  bool requested = false;  ///< has sent at least one line
  hal::Time connected{};
};

namespace {

int topic_index(const std::string& t) {
  for (std::size_t i = 0; i < kTopics.size(); ++i) {
    if (t == kTopics[i]) return static_cast<int>(i);
  }
  return -1;
}

void set_nonblock(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

int make_listener(const std::string& path, int mode) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) throw std::runtime_error("socket path too long: " + path);
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::exists(parent)) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw std::runtime_error("cannot create " + parent.string() + ": " + ec.message());
  }
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) throw std::runtime_error(path + " exists and is not a socket");
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool live = ::connect(probe, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    ::close(probe);
    if (live) throw std::runtime_error("another attentiond is listening on " + path);
    ::unlink(path.c_str());  // stale socket from a crashed run
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error("cannot bind " + path + ": " + std::strerror(e));
  }
  ::chmod(path.c_str(), static_cast<mode_t>(mode));
  if (::listen(fd, 16) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error("listen on " + path + ": " + std::strerror(e));
  }
  return fd;
}

}  // namespace

std::string dump_line(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string error_response(const nlohmann::json& id, const std::string& code, const std::string& message) {
  return dump_line({{"id", id}, {"ok", false}, {"error", {{"code", code}, {"message", message}}}});
}

namespace {
/// One error line without a request id (for connection-level errors).
std::string error_line(const char* code, const std::string& message) { return error_response(nullptr, code, message); }
}  // namespace

ParsedRequest parse_request(std::string_view line) {
  ParsedRequest r;
  r.id = nullptr;
  auto fail = [&](const char* code, std::string msg) {
    r.op.clear();
    r.error_code = code;
    r.error_message = std::move(msg);
    return r;
  };
  try {
    r.body = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e400
    return fail("parse_error", std::string("malformed JSON: ") + e.what());
  }
  if (!r.body.is_object()) return fail("bad_request", "a request is a JSON object {\"id\":..,\"op\":..}");
  if (auto it = r.body.find("id"); it != r.body.end()) r.id = *it;
  auto op = r.body.find("op");
  if (op == r.body.end() || !op->is_string()) return fail("bad_request", "missing string field 'op'");
  r.op = op->get<std::string>();
  return r;
}

std::vector<std::size_t> requested_topics(const nlohmann::json& request) {
  std::vector<std::size_t> out;
  auto it = request.find("topics");
  if (it == request.end()) {
    for (std::size_t i = 0; i < kTopics.size(); ++i) out.push_back(i);
    return out;
  }
  if (!it->is_array()) throw ApiError("bad_args", "'topics' must be a list of strings");
  for (const auto& t : *it) {
    if (!t.is_string()) throw ApiError("bad_args", "'topics' must be a list of strings");
    const int i = topic_index(t.get<std::string>());
    if (i < 0) throw ApiError("bad_args", "unknown topic '" + t.get<std::string>() + "'");
    out.push_back(static_cast<std::size_t>(i));
  }
  return out;
}

CommandServer::CommandServer(ServerBackend& backend, std::string path, int mode, std::vector<int> inherited_fds,
                             const config::DaemonParams& limits, Doorbell& events_bell)
    : backend_(backend), path_(std::move(path)), buffer_bytes_(static_cast<std::size_t>(limits.client_buffer_bytes)),
      max_clients_(limits.max_clients), bell_(events_bell),
      idle_timeout_(hal::from_seconds(limits.client_idle_timeout_s)),
      history_limit_(static_cast<std::size_t>(limits.event_history)) {
  std::random_device rd;
  run_id_ = fmt::format("{:08x}{:08x}", rd(), rd());
  if (!inherited_fds.empty()) {
    listen_fd_ = inherited_fds.front();
    activated_ = true;
    set_nonblock(listen_fd_);
    sockaddr_un a{};
    socklen_t len = sizeof a;
    if (::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0 && a.sun_path[0]) path_ = a.sun_path;
    for (std::size_t i = 1; i < inherited_fds.size(); ++i) ::close(inherited_fds[i]);
  } else {
    listen_fd_ = make_listener(path_, mode);
    created_ = true;
  }
  epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = 0;  // 0 = listener
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev);
  ev.data.u64 = 1;  // 1 = events bell
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, bell_.fd(), &ev);
}

CommandServer::~CommandServer() {
  close_all();
  if (epoll_fd_ >= 0) ::close(epoll_fd_);
}

void CommandServer::close_all() {
  for (auto& c : clients_) {
    if (!c->dead) ::close(c->info.fd);
    c->dead = true;
  }
  clients_.clear();
  stats_.clients = 0;
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    if (created_) ::unlink(path_.c_str());
  }
}

void CommandServer::run(const std::atomic<bool>& stop, LoopStats& stats) {
  epoll_event evs[32];
  while (!stop.load(std::memory_order_relaxed)) {
    stats.beat(hal::Clock::now());
    const int n = ::epoll_wait(epoll_fd_, evs, 32, 100);
    const hal::Time t0 = hal::Clock::now();
    bool events_rung = false;
    for (int i = 0; i < n; ++i) {
      const std::uint64_t tag = evs[i].data.u64;
      if (tag == 0) {
        accept_clients();
        continue;
      }
      if (tag == 1) {
        events_rung = true;
        continue;
      }
      for (auto& c : clients_) {
        if (c->info.id != tag || c->dead) continue;
        if (evs[i].events & (EPOLLERR | EPOLLHUP)) {
          if (evs[i].events & EPOLLIN) on_readable(*c);
          if (!c->dead) drop(*c, "hung up");
        } else {
          if (evs[i].events & EPOLLIN) on_readable(*c);
          if (!c->dead && (evs[i].events & EPOLLOUT)) on_writable(*c);
        }
        break;
      }
    }
    if (events_rung) bell_.wait(std::chrono::milliseconds(0));
    // Events are drained every pass (also on timeout) so a missed ring costs <= 100 ms.
    backend_.drain_events([this](const Event& e) { broadcast(e); });
    if (requests_) {
      requests_->drain([this](RequestChannel::Request& r) {
        std::vector<std::string> none;
        r.reply(respond(nullptr, r.line, none));
      });
    }
    close_idle(t0);
    reap();
    stats.loop_done(hal::Clock::now() - t0);
  }
}

void CommandServer::accept_clients() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    ucred cred{};
    socklen_t len = sizeof cred;
    ::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len);
    if (static_cast<int>(clients_.size()) >= max_clients_ && !evict_idle()) {
      stats_.refused++;
      spdlog::warn("server: refusing client pid={} uid={}: {} clients already connected, all active", cred.pid,
                   cred.uid, clients_.size());
      const std::string msg =
          R"({"ok":false,"error":{"code":"busy","message":"too many clients"}})"
          "\n";
      [[maybe_unused]] auto w = ::send(fd, msg.data(), msg.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      continue;
    }
    auto c = std::make_unique<Client>();
    c->info = {fd, cred.pid, static_cast<int>(cred.uid), static_cast<int>(cred.gid), next_client_++ + 1};
    c->connected = hal::Clock::now();
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = c->info.id;
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev);
    stats_.connections++;
    spdlog::info("server: client {} connected (pid={} uid={} gid={})", c->info.id - 1, cred.pid, cred.uid, cred.gid);
    nlohmann::json hello = {{"hello", "attentiond"},
                            {"version", ATT_VERSION},
                            {"protocol", kProtocolVersion},
                            {"ops", backend_.ops()},
                            {"topics", kTopics},
                            {"run", run_id_}};
    Client& ref = *c;
    clients_.push_back(std::move(c));
    stats_.clients = static_cast<int>(clients_.size());
    send(ref, dump_line(hello));
  }
}

void CommandServer::on_readable(Client& c) {
  char buf[8192];
  for (;;) {
    const ssize_t n = ::recv(c.info.fd, buf, sizeof buf, 0);
    if (n > 0) {
      c.in.append(buf, static_cast<std::size_t>(n));
      std::size_t start = 0;
      for (;;) {
        const std::size_t nl = c.in.find('\n', start);
        if (nl == std::string::npos) break;
        std::string line = c.in.substr(start, nl - start);
        start = nl + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        c.requested = true;
        if (!line.empty()) handle_line(c, line);
        if (c.dead) return;
      }
      c.in.erase(0, start);
      if (c.in.size() > kMaxLineBytes) {
        stats_.errors++;
        send(c, error_line("line_too_long", "request line over 64 KiB"));
        flush(c);
        drop(c, "request line over 64 KiB");
        return;
      }
      continue;
    }
    if (n == 0) {
      drop(c, "closed by peer");
      return;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK) return;
    if (errno == EINTR) continue;
    drop(c, std::string("recv: ") + std::strerror(errno));
    return;
  }
}

void CommandServer::handle_line(Client& c, const std::string& line) {
  std::vector<std::string> replay;
  send(c, respond(&c, line, replay));
  for (const std::string& l : replay) send(c, l);  // after the response, oldest first
  stats_.replayed += replay.size();
}

std::string CommandServer::respond(Client* c, const std::string& line, std::vector<std::string>& replay) {
  stats_.requests++;
  const ParsedRequest req = parse_request(line);
  auto error = [&](const std::string& code, const std::string& msg) {
    stats_.errors++;
    return error_response(req.id, code, msg);
  };
  if (!req.error_code.empty()) return error(req.error_code, req.error_message);
  try {
    nlohmann::json result;
    if (req.op == "ping") {
      result = {{"pong", true}};
    } else if (req.op == "subscribe" || req.op == "unsubscribe") {
      // in-process callers (the sinks) read the output stream themselves
      if (c == nullptr) throw ApiError("unknown_op", "'" + req.op + "' is for socket clients");
      result = subscribe(*c, req, replay);
    } else {
      result = backend_.handle(req.op, req.body);
    }
    return dump_line({{"id", req.id}, {"ok", true}, {"result", result}});
  } catch (const ApiError& e) {
    return error(e.code(), e.what());
  } catch (const nlohmann::json::exception& e) {
    return error("bad_args", e.what());
  } catch (const std::exception& e) {
    return error("internal", e.what());
  }
}

nlohmann::json CommandServer::subscribe(Client& c, const ParsedRequest& req, std::vector<std::string>& replay) {
  const bool on = req.op == "subscribe";
  std::optional<std::uint64_t> since;
  if (auto it = req.body.find("since"); it != req.body.end()) {
    if (!on || !it->is_number_unsigned()) throw ApiError("bad_args", "'since' is the last seq seen (an integer >= 0), on subscribe");
    since = it->get<std::uint64_t>();
  }
  for (const std::size_t i : requested_topics(req.body)) c.topics.set(i, on);
  nlohmann::json now = nlohmann::json::array();
  for (std::size_t i = 0; i < kTopics.size(); ++i) {
    if (c.topics.test(i)) now.push_back(kTopics[i]);
  }
  nlohmann::json result = {{"topics", now}, {"run", run_id_}, {"last_seq", last_seq_}};
  if (!since) return result;
  for (const Kept& k : history_) {
    if (k.seq > *since && k.topic >= 0 && c.topics.test(static_cast<std::size_t>(k.topic))) replay.push_back(k.line);
  }
  // complete: every event after `since` is still kept (or there were none); a since
  // beyond the last seq is from another run (seq restarts with the daemon)
  const bool complete = *since >= forgotten_upto_ && *since <= last_seq_;
  result["replayed"] = replay.size();
  result["complete"] = complete;
  result["oldest_kept_seq"] = history_.empty() ? last_seq_ + 1 : history_.front().seq;
  if (!complete && *since <= last_seq_) result["lost"] = {*since + 1, forgotten_upto_};
  if (*since > last_seq_) result["lost"] = "since is after this run's last seq: another run (see 'run')";
  return result;
}

void CommandServer::send(Client& c, const std::string& line) {
  if (c.dead) return;
  if (c.out.size() - c.out_pos + line.size() + 1 > buffer_bytes_) {
    stats_.slow_disconnects++;
    const std::string why = "output buffer full (" + std::to_string(buffer_bytes_) + " bytes): client is not reading";
    drop(c, why);
    if (publish_) {
      Event e;
      e.kind = EventKind::kClientDropped;
      e.stamp = hal::Clock::now();
      e.name.set(fmt::format("{} (pid {} uid {})", c.info.id - 1, c.info.pid, c.info.uid));
      e.detail.set(why);
      publish_(e);
    }
    return;
  }
  if (c.out_pos > 0 && c.out_pos == c.out.size()) {
    c.out.clear();
    c.out_pos = 0;
  }
  c.out += line;
  c.out += '\n';
  flush(c);
}

void CommandServer::flush(Client& c) {
  while (!c.dead && c.out_pos < c.out.size()) {
    const ssize_t n = ::send(c.info.fd, c.out.data() + c.out_pos, c.out.size() - c.out_pos, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.out_pos += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n < 0 && errno == EINTR) continue;
    drop(c, std::string("send: ") + std::strerror(errno));
    return;
  }
  if (c.dead) return;
  if (c.out_pos == c.out.size()) {
    c.out.clear();
    c.out_pos = 0;
  } else if (c.out_pos > (1u << 16)) {
    c.out.erase(0, c.out_pos);
    c.out_pos = 0;
  }
  const bool want = c.out_pos < c.out.size();
  if (want != c.want_write) {
    epoll_event ev{};
    ev.events = EPOLLIN | (want ? EPOLLOUT : 0u);
    ev.data.u64 = c.info.id;
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, c.info.fd, &ev);
    c.want_write = want;
  }
}

void CommandServer::on_writable(Client& c) { flush(c); }

void CommandServer::drop(Client& c, const std::string& reason) {
  if (c.dead) return;
  c.dead = true;
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c.info.fd, nullptr);
  ::close(c.info.fd);
  spdlog::info("server: client {} (pid={} uid={}) disconnected: {}", c.info.id - 1, c.info.pid, c.info.uid, reason);
}

void CommandServer::broadcast(const Event& e) {
  if (console_) console_(e);
  const int t = topic_index(topic(e.kind));
  std::string line;
  if (history_limit_ > 0) {
    line = dump_line(to_json(e, backend_.origin()));
    history_.push_back({e.seq, t, line});
    while (history_.size() > history_limit_) {
      forgotten_upto_ = std::max(forgotten_upto_, history_.front().seq);
      history_.pop_front();
    }
  }
  last_seq_ = std::max(last_seq_, e.seq);
  for (auto& c : clients_) {
    if (c->dead || t < 0 || !c->topics.test(static_cast<std::size_t>(t))) continue;
    if (line.empty()) line = dump_line(to_json(e, backend_.origin()));
    send(*c, line);
    stats_.events_sent++;
  }
}

void CommandServer::close_idle(hal::Time now) {
  for (auto& c : clients_) {
    if (c->dead || c->requested || now - c->connected < idle_timeout_) continue;
    const double s = std::chrono::duration<double>(idle_timeout_).count();
    send(*c, error_line("idle_timeout", fmt::format("no request within {:g} s", s)));
    flush(*c);
    stats_.idle_disconnects++;
    drop(*c, fmt::format("idle: no request within {:g} s", s));
  }
}

bool CommandServer::evict_idle() {
  Client* oldest = nullptr;
  for (auto& c : clients_) {
    if (c->dead || c->requested) continue;
    if (!oldest || c->connected < oldest->connected) oldest = c.get();
  }
  if (!oldest) return false;
  send(*oldest, error_line("evicted", "server full: an idle connection gives its slot to a new client"));
  flush(*oldest);
  stats_.idle_disconnects++;
  drop(*oldest, "evicted: server full and this connection never sent a request");
  reap();
  return true;
}

void CommandServer::reap() {
  std::erase_if(clients_, [](const std::unique_ptr<Client>& c) { return c->dead; });
  stats_.clients = static_cast<int>(clients_.size());
}

}  // namespace att::daemon
