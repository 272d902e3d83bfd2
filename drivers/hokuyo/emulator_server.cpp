#include "drivers/hokuyo/emulator_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace att::drivers::hokuyo {
namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
bool write_all(int fd, const std::string& s, bool sock) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = sock ? ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL) : ::write(fd, s.data() + off, s.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd p{fd, POLLOUT, 0};
        ::poll(&p, 1, 50);
        continue;
      }
      return false;
    }
    off += static_cast<std::size_t>(n);
  }
  return true;
}
}  // namespace

EmulatorServer::EmulatorServer(Factory factory) : factory_(std::move(factory)) {}
EmulatorServer::~EmulatorServer() { stop(); }

void EmulatorServer::start_tcp(const std::string& address, int port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) throw std::runtime_error("bad address " + address);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_fd_, 4) != 0) {
    const std::string e = std::strerror(errno);
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw std::runtime_error("cannot listen on " + address + ":" + std::to_string(port) + ": " + e);
  }
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  thread_ = std::thread([this] { serve_tcp(); });
}

void EmulatorServer::start_pty(const std::string& link_path) {
  char name[256];
  termios t{};
  ::cfmakeraw(&t);
  if (::openpty(&pty_master_, &pty_slave_, name, &t, nullptr) != 0) {
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  }
  pty_path_ = name;
  if (!link_path.empty()) {
    ::unlink(link_path.c_str());
    if (::symlink(name, link_path.c_str()) != 0) throw std::runtime_error("cannot create symlink " + link_path);
    link_path_ = link_path;
  }
  thread_ = std::thread([this] { serve_pty(); });
}

void EmulatorServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (pty_master_ >= 0) ::close(pty_master_);
  if (pty_slave_ >= 0) ::close(pty_slave_);
  listen_fd_ = pty_master_ = pty_slave_ = -1;
  if (!link_path_.empty()) ::unlink(link_path_.c_str());
  link_path_.clear();
}

void EmulatorServer::serve_tcp() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    if (unplugged_) {
      ::close(fd);
      continue;
    }
    ++connections_;
    session(fd, false);
    ::close(fd);
  }
}

void EmulatorServer::serve_pty() {
  ++connections_;
  session(pty_master_, true);
}

void EmulatorServer::set_faults(const EmulatorFaults& f) {
  std::lock_guard<std::mutex> l(control_m_);
  faults_ = f;
  faults_changed_ = true;
}

void EmulatorServer::jump_clock(double delta_ms) {
  std::lock_guard<std::mutex> l(control_m_);
  clock_jump_ms_ += delta_ms;
}

void EmulatorServer::session(int fd, bool is_pty) {
  auto emu = factory_();
  kick_ = false;
  {
    std::lock_guard<std::mutex> l(control_m_);
    if (faults_) emu->set_faults(*faults_);
    faults_changed_ = false;
  }
  char buf[1024];
  bool await_output = false;  // faults changed in this session: their first output not yet seen
  while (!stop_) {
    {
      std::lock_guard<std::mutex> l(control_m_);
      if (faults_changed_ && faults_) {
        emu->set_faults(*faults_);
        effect_s_ = now_s();
        await_output = true;
      }
      faults_changed_ = false;
      if (clock_jump_ms_ != 0) {
        emu->time_offset_ms += clock_jump_ms_;
        clock_jump_ms_ = 0;
        effect_s_ = now_s();
      }
    }
    const double t = now_s();
    const std::string scan = emu->tick(t);
    if (await_output && emu->fault_output_s() > 0) {  // the first output the new setting shaped
      effect_s_ = emu->fault_output_s();
      await_output = false;
    }
    if (!scan.empty() && unplugged_ && !is_pty) {
      write_all(fd, scan.substr(0, scan.size() / 2), true);  // the cable goes mid-scan
      effect_s_ = now_s();
      return;
    }
    if (!scan.empty()) {
      if (!write_all(fd, scan, !is_pty)) return;
      ++scans_;
    }
    if (emu->wants_disconnect() || kick_) {
      if (!is_pty) return;
      kick_ = false;
    }
    double wait = emu->streaming() ? std::max(0.0, std::min(0.02, (t + emu->scan_period_s() / 4) - now_s())) : 0.02;
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(wait * 1000) + 1);
    if (r > 0 && (p.revents & POLLIN)) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n == 0 && !is_pty) return;
      if (n < 0 && errno != EAGAIN && errno != EINTR && errno != EIO) return;
      if (n > 0) {
        const std::string reply = emu->on_bytes(std::string_view(buf, static_cast<std::size_t>(n)), now_s());
        if (!reply.empty() && !write_all(fd, reply, !is_pty)) return;
      }
    } else if (r > 0 && (p.revents & (POLLHUP | POLLERR)) && !is_pty) {
      return;
    } else if (r > 0 && is_pty && (p.revents & POLLHUP)) {
      // no slave opened yet (or closed): wait
      ::usleep(10000);
    }
  }
}

}  // namespace att::drivers::hokuyo
