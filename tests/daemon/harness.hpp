#pragma once
// Test harness: starts the real attentiond binary as a child process with a temporary
// socket (and optionally a NOTIFY_SOCKET the test binds), and a tiny protocol client.
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tools/attentionctl/client.hpp"

namespace att::test {

namespace fs = std::filesystem;

inline std::string read_file(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A unique temporary directory, removed at destruction.
struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/att-daemon-test-XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name, const std::string& content = {}) const {
    const auto p = (path / name).string();
    if (!content.empty()) std::ofstream(p) << content;
    return p;
  }
};

/// Datagram socket standing in for systemd's NOTIFY_SOCKET.
struct NotifySocket {
  int fd = -1;
  std::string path;
  explicit NotifySocket(const std::string& p) : path(p) {
    fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, p.c_str(), p.size() + 1);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  ~NotifySocket() {
    ::close(fd);
    ::unlink(path.c_str());
  }
  /// Waits for a datagram containing `what`; returns every datagram seen meanwhile.
  bool wait_for(const std::string& what, std::chrono::milliseconds timeout, std::vector<std::string>* seen = nullptr) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      timeval tv{0, 100 * 1000};
      ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
      char buf[1024];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) continue;
      std::string m(buf, static_cast<std::size_t>(n));
      if (seen) seen->push_back(m);
      if (m.find(what) != std::string::npos) return true;
    }
    return false;
  }
};

/// The attentiond child process.
class Daemon {
 public:
  Daemon(std::vector<std::string> args, const TempDir& dir, std::vector<std::string> env = {},
         int inherit_fd = -1)
      : out_(dir.file("stdout.txt")), err_(dir.file("stderr.txt")) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int o = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(o, 1);
      ::dup2(e, 2);
      ::unsetenv("NOTIFY_SOCKET");
      ::unsetenv("JOURNAL_STREAM");
      for (const auto& kv : env) ::putenv(const_cast<char*>(kv.c_str()));
      if (inherit_fd >= 0) {
        ::dup2(inherit_fd, 3);
        ::setenv("LISTEN_FDS", "1", 1);
        ::setenv("LISTEN_PID", std::to_string(::getpid()).c_str(), 1);
      }
      std::vector<char*> argv;
      static std::string bin = ATTENTIOND_BIN;
      argv.push_back(bin.data());
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(bin.c_str(), argv.data());
      _exit(127);
    }
  }
  ~Daemon() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  /// Waits until the socket accepts connections (or the process died). Under ASan on a loaded
  /// 2-core machine the daemon takes 10-25 s to start (model files parsed at -O1).
  bool wait_socket(const std::string& path, std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (poll_exit()) return false;
      try {
        ctl::Client c(path, std::chrono::milliseconds(500));
        return true;
      } catch (...) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  bool poll_exit() {
    if (exited_) return true;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      exited_ = true;
      status_ = st;
    }
    return exited_;
  }
  /// Waits for exit; returns the exit code (-signal if killed) or nullopt on timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!poll_exit()) {
      if (std::chrono::steady_clock::now() > end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -WTERMSIG(status_);
  }
  void signal(int s) { ::kill(pid_, s); }
  pid_t pid() const { return pid_; }
  std::string out() const { return read_file(out_); }
  std::string err() const { return read_file(err_); }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string out_, err_;
};

inline std::string source(const std::string& rel) { return std::string(ATT_SOURCE_ROOT) + "/" + rel; }

}  // namespace att::test
