#include "daemon/sdnotify.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "daemon/log.hpp"

using namespace att::daemon;

namespace {

struct Listener {
  int fd = -1;
  std::string path;
  explicit Listener(bool abstract) {
    fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    path = (abstract ? "@att-notify-test-" : "/tmp/att-notify-test-") + std::to_string(::getpid());
    std::memcpy(a.sun_path, path.c_str(), path.size());
    if (abstract) a.sun_path[0] = '\0';
    else ::unlink(path.c_str());
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size() + (abstract ? 0 : 1));
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), len), 0) << std::strerror(errno);
    timeval tv{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Listener() {
    ::close(fd);
    if (path[0] == '/') ::unlink(path.c_str());
  }
  std::string recv() {
    char buf[512];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }
};

}  // namespace

TEST(Notifier, DisabledWithoutNotifySocket) {
  ::unsetenv("NOTIFY_SOCKET");
  Notifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.ready());
}

TEST(Notifier, SendsToAPathSocket) {
  Listener l(false);
  ::setenv("NOTIFY_SOCKET", l.path.c_str(), 1);
  Notifier n;
  ASSERT_TRUE(n.enabled());
  EXPECT_TRUE(n.ready());
  EXPECT_EQ(l.recv(), "READY=1");
  EXPECT_TRUE(n.status("3 persons"));
  EXPECT_EQ(l.recv(), "STATUS=3 persons");
  ::unsetenv("NOTIFY_SOCKET");
}

TEST(Notifier, SendsToAnAbstractSocket) {
  Listener l(true);
  ::setenv("NOTIFY_SOCKET", l.path.c_str(), 1);
  Notifier n;
  EXPECT_TRUE(n.watchdog());
  EXPECT_EQ(l.recv(), "WATCHDOG=1");
  EXPECT_TRUE(n.stopping());
  EXPECT_EQ(l.recv(), "STOPPING=1");
  ::unsetenv("NOTIFY_SOCKET");
}

TEST(SocketActivation, OnlyForOurPid) {
  ::setenv("LISTEN_PID", "1", 1);
  ::setenv("LISTEN_FDS", "1", 1);
  EXPECT_TRUE(listen_fds().empty());
  EXPECT_EQ(std::getenv("LISTEN_FDS"), nullptr);  // unset for children
  ::setenv("LISTEN_PID", std::to_string(::getpid()).c_str(), 1);
  ::setenv("LISTEN_FDS", "2", 1);
  const auto fds = listen_fds(false);
  ASSERT_EQ(fds.size(), 2u);
  EXPECT_EQ(fds[0], 3);
  EXPECT_EQ(fds[1], 4);
  ::unsetenv("LISTEN_PID");
  ::unsetenv("LISTEN_FDS");
}

TEST(Watchdog, PeriodFromEnvironment) {
  ::unsetenv("WATCHDOG_PID");
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  ASSERT_TRUE(watchdog_period().has_value());
  EXPECT_EQ(watchdog_period()->count(), 3000000);
  ::setenv("WATCHDOG_PID", "1", 1);
  EXPECT_FALSE(watchdog_period().has_value());
  ::unsetenv("WATCHDOG_PID");
  ::unsetenv("WATCHDOG_USEC");
}

TEST(RateLimit, AllowsOncePerIntervalAndCountsSuppressed) {
  RateLimit r(std::chrono::milliseconds(100));
  const auto t0 = att::hal::Clock::now();
  std::uint64_t sup = 99;
  EXPECT_TRUE(r.allow(t0, &sup));
  EXPECT_EQ(sup, 0u);
  EXPECT_FALSE(r.allow(t0 + std::chrono::milliseconds(10)));
  EXPECT_FALSE(r.allow(t0 + std::chrono::milliseconds(50)));
  EXPECT_TRUE(r.allow(t0 + std::chrono::milliseconds(150), &sup));
  EXPECT_EQ(sup, 2u);
}
