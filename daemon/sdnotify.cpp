#include "daemon/sdnotify.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace att::daemon {

Notifier::Notifier() {
  const char* p = std::getenv("NOTIFY_SOCKET");
  if (!p || !*p || (p[0] != '/' && p[0] != '@')) return;
  path_ = p;
  if (path_.size() >= sizeof(sockaddr_un::sun_path)) return;
  if (path_[0] == '@') path_[0] = '\0';
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
}

Notifier::~Notifier() {
  if (fd_ >= 0) ::close(fd_);
}

bool Notifier::send(const std::string& state) const {
  if (fd_ < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path_.data(), path_.size());
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path_.size() + (path_[0] == '\0' ? 0 : 1));
  const ssize_t n = ::sendto(fd_, state.data(), state.size(), MSG_NOSIGNAL | MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(&addr), len);
  return n == static_cast<ssize_t>(state.size());
}

std::optional<std::chrono::microseconds> watchdog_period() {
  const char* us = std::getenv("WATCHDOG_USEC");
  if (!us) return std::nullopt;
  if (const char* pid = std::getenv("WATCHDOG_PID")) {
    if (std::strtol(pid, nullptr, 10) != ::getpid()) return std::nullopt;
  }
  const long long v = std::strtoll(us, nullptr, 10);
  if (v <= 0) return std::nullopt;
  return std::chrono::microseconds(v);
}

std::vector<int> listen_fds(bool unset_env) {
  std::vector<int> fds;
  const char* pid = std::getenv("LISTEN_PID");
  const char* n = std::getenv("LISTEN_FDS");
  if (pid && n && std::strtol(pid, nullptr, 10) == ::getpid()) {
    const long count = std::strtol(n, nullptr, 10);
    constexpr int kFirst = 3;  // SD_LISTEN_FDS_START
    for (long i = 0; i < count && i < 64; ++i) {
      const int fd = kFirst + static_cast<int>(i);
      ::fcntl(fd, F_SETFD, FD_CLOEXEC);
      fds.push_back(fd);
    }
  }
  if (unset_env) {
    ::unsetenv("LISTEN_PID");
    ::unsetenv("LISTEN_FDS");
    ::unsetenv("LISTEN_FDNAMES");
  }
  return fds;
}

}  // namespace att::daemon
