#include "drivers/hokuyo/byte_stream.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace att::drivers::hokuyo {
namespace {

class FdStream : public ByteStream {
 public:
  ~FdStream() override { FdStream::close(); }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool is_open() const override { return fd_ >= 0; }
  bool write_all(std::string_view b) override {
    while (!b.empty()) {
      const ssize_t n = send_or_write(b);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN) {
          pollfd p{fd_, POLLOUT, 0};
          if (::poll(&p, 1, 200) <= 0) return false;
          continue;
        }
        return false;
      }
      b.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }
  long read_some(char* buf, std::size_t size, std::chrono::milliseconds timeout) override {
    if (fd_ < 0) return -1;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r == 0) return 0;
    if (r < 0) return errno == EINTR ? 0 : -1;
    if (p.revents & (POLLERR | POLLNVAL)) return -1;
    const ssize_t n = ::read(fd_, buf, size);
    if (n > 0) return static_cast<long>(n);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    return -1;  // EOF or error (POLLHUP lands here too)
  }

 protected:
  virtual ssize_t send_or_write(std::string_view b) { return ::write(fd_, b.data(), b.size()); }
  int fd_ = -1;
};

class TcpStream final : public FdStream {
 public:
  TcpStream(std::string host, int port) : host_(std::move(host)), port_(port) {}
  bool open(std::string& err) override {
    close();
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    const int g = ::getaddrinfo(host_.c_str(), std::to_string(port_).c_str(), &hints, &res);
    if (g != 0) {
      err = "cannot resolve " + host_ + ": " + gai_strerror(g);
      return false;
    }
    int last = 0;
    for (addrinfo* a = res; a; a = a->ai_next) {
      const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
      if (fd < 0) continue;
      if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
        const int one = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        fd_ = fd;
        break;
      }
      last = errno;
      ::close(fd);
    }
    ::freeaddrinfo(res);
    if (fd_ < 0) {
      err = "cannot connect to " + describe() + ": " + std::strerror(last);
      return false;
    }
    return true;
  }
  std::string describe() const override { return "tcp://" + host_ + ":" + std::to_string(port_); }

 protected:
  ssize_t send_or_write(std::string_view b) override { return ::send(fd_, b.data(), b.size(), MSG_NOSIGNAL); }

 private:
  std::string host_;
  int port_;
};

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    default: return B0;
  }
}

class SerialStream final : public FdStream {
 public:
  SerialStream(std::string dev, int baud) : dev_(std::move(dev)), baud_(baud) {}
  bool open(std::string& err) override {
    close();
    const int fd = ::open(dev_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
      err = "cannot open " + dev_ + ": " + std::strerror(errno);
      return false;
    }
    termios t{};
    if (::tcgetattr(fd, &t) != 0) {
      err = dev_ + " is not a terminal: " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    const speed_t s = baud_constant(baud_);
    if (s != B0) {
      ::cfsetispeed(&t, s);
      ::cfsetospeed(&t, s);
    }
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (::tcsetattr(fd, TCSANOW, &t) != 0) {
      err = "cannot configure " + dev_ + ": " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    ::tcflush(fd, TCIOFLUSH);
    fd_ = fd;
    return true;
  }
  std::string describe() const override { return "serial://" + dev_ + "@" + std::to_string(baud_); }

 private:
  std::string dev_;
  int baud_;
};

}  // namespace

std::unique_ptr<ByteStream> make_tcp_stream(std::string host, int port) {
  return std::make_unique<TcpStream>(std::move(host), port);
}
std::unique_ptr<ByteStream> make_serial_stream(std::string device, int baud) {
  return std::make_unique<SerialStream>(std::move(device), baud);
}

}  // namespace att::drivers::hokuyo
