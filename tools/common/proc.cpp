#include "tools/common/proc.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <thread>
#include <fstream>
#include <iterator>
#include <sstream>

namespace att::tools {

std::map<int, ThreadTicks> thread_ticks(pid_t pid) {
  std::map<int, ThreadTicks> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream f(dir + "/" + e->d_name + "/stat");
    std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const auto l = s.find('('), r = s.rfind(')');
    if (l == std::string::npos || r == std::string::npos) continue;
    std::istringstream rest(s.substr(r + 2));
    std::string tok;
    long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> tok; ++i) {
      if (i == 14) utime = std::stoll(tok);
      if (i == 15) stime = std::stoll(tok);
    }
    long long ns = 0;
    std::ifstream(dir + "/" + e->d_name + "/schedstat") >> ns;
    out[std::atoi(e->d_name)] = {s.substr(l + 1, r - l - 1), utime + stime, ns};
  }
  closedir(d);
  return out;
}

pid_t spawn_quiet(const std::vector<std::string>& args, int fifo_priority) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int devnull = ::open("/dev/null", O_WRONLY);
  if (devnull >= 0) ::dup2(devnull, 1);
  if (fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = fifo_priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0) std::fprintf(stderr, "%s: SCHED_FIFO refused\n", args[0].c_str());
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  std::fprintf(stderr, "cannot run %s\n", argv[0]);
  ::_exit(127);
}

void stop_process(pid_t pid, std::chrono::milliseconds grace) {
  ::kill(pid, SIGTERM);
  int st = 0;
  const auto until = std::chrono::steady_clock::now() + grace;
  while (std::chrono::steady_clock::now() < until) {
    if (::waitpid(pid, &st, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &st, 0);
}

std::optional<nlohmann::json> socket_request(const std::string& path, const std::string& line, int attempts,
                                             pid_t watch, std::string& why) {
  for (int attempt = 0; attempt < attempts; ++attempt) {
    int st = 0;
    if (watch > 0 && ::waitpid(watch, &st, WNOHANG) == watch) {
      why = "the daemon exited (status " + std::to_string(st) + ")";
      return std::nullopt;
    }
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      const std::string req = line + "\n";
      ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
      std::string buf;
      char tmp[65536];
      for (;;) {
        const ssize_t n = ::recv(fd, tmp, sizeof tmp, 0);
        if (n <= 0) break;
        buf.append(tmp, static_cast<std::size_t>(n));
        std::size_t at = 0, nl;
        while ((nl = buf.find('\n', at)) != std::string::npos) {
          nlohmann::json j = nlohmann::json::parse(buf.substr(at, nl - at), nullptr, false);
          at = nl + 1;
          if (!j.is_discarded() && j.contains("id")) {
            ::close(fd);
            return j;
          }
        }
        buf.erase(0, at);
      }
    }
    ::close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  why = "no answer on " + path;
  return std::nullopt;
}

}  // namespace att::tools
