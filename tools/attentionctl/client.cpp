#include "tools/attentionctl/client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace att::ctl {

Client::Client(const std::string& path, std::chrono::milliseconds timeout) : timeout_(timeout) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path) throw std::runtime_error("socket path too long: " + path);
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("cannot connect to " + path + ": " + std::strerror(e) +
                             (e == ENOENT || e == ECONNREFUSED ? " (is attentiond running? --socket PATH)" : ""));
  }
  auto g = read_line(timeout_);
  if (!g) throw std::runtime_error("no greeting from " + path);
  greeting_ = nlohmann::json::parse(*g);
}

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<std::string> Client::read_line(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const std::size_t nl = buf_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buf_.substr(0, nl);
      buf_.erase(0, nl + 1);
      return line;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return std::nullopt;
    char tmp[65536];
    const ssize_t n = ::recv(fd_, tmp, sizeof tmp, 0);
    if (n <= 0) throw std::runtime_error("attentiond closed the connection");
    buf_.append(tmp, static_cast<std::size_t>(n));
  }
}

std::optional<nlohmann::json> Client::next(std::chrono::milliseconds timeout) {
  auto line = read_line(timeout);
  if (!line) return std::nullopt;
  return nlohmann::json::parse(*line);
}

nlohmann::json Client::request(const std::string& op, nlohmann::json args) {
  const long id = next_id_++;
  args["id"] = id;
  args["op"] = op;
  const std::string line = args.dump() + "\n";
  std::size_t off = 0;
  while (off < line.size()) {
    const ssize_t n = ::send(fd_, line.data() + off, line.size() - off, MSG_NOSIGNAL);
    if (n <= 0) throw std::runtime_error(std::string("send: ") + std::strerror(errno));
    off += static_cast<std::size_t>(n);
  }
  for (;;) {
    auto j = next(timeout_);
    if (!j) throw std::runtime_error("no response to '" + op + "' within " + std::to_string(timeout_.count()) + " ms");
    if (j->contains("event")) {
      if (on_event) on_event(*j);
      continue;
    }
    if (j->contains("id") && (*j)["id"] == id) return *j;
  }
}

}  // namespace att::ctl
