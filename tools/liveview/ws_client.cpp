#include "tools/liveview/ws_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

namespace att::tools {

WsClient::WsClient(const std::string& host, int port, const std::string& subprotocol) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) throw std::runtime_error("not an IPv4 address: " + host);
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
    throw std::runtime_error("connect " + host + ":" + std::to_string(port) + ": " + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  const std::string req = "GET / HTTP/1.1\r\nHost: " + host + ":" + std::to_string(port) +
                          "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                          "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: " + subprotocol + "\r\n\r\n";
  if (::send(fd_, req.data(), req.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(req.size()))
    throw std::runtime_error("cannot send the handshake");
  // the response head
  std::string head;
  while (head.find("\r\n\r\n") == std::string::npos) {
    if (!fill(buf_.size() + 1, 5000)) throw std::runtime_error("no handshake response");
    head.assign(buf_.begin(), buf_.end());
  }
  const std::size_t end = head.find("\r\n\r\n") + 4;
  if (head.rfind("HTTP/1.1 101", 0) != 0) throw std::runtime_error("handshake refused: " + head.substr(0, head.find("\r\n")));
  if (head.find(subprotocol) == std::string::npos) throw std::runtime_error("the server did not accept " + subprotocol);
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(end));
}

WsClient::~WsClient() {
  if (fd_ >= 0) ::close(fd_);
}

bool WsClient::fill(std::size_t need, int timeout_ms) {
  while (buf_.size() < need) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    std::uint8_t tmp[65536];
    const ssize_t n = ::recv(fd_, tmp, sizeof tmp, 0);
    if (n <= 0) {
      closed_ = true;
      return false;
    }
    buf_.insert(buf_.end(), tmp, tmp + n);
  }
  return true;
}

void WsClient::send_frame(std::uint8_t opcode, const std::uint8_t* p, std::size_t n) {
  std::vector<std::uint8_t> f;
  f.push_back(static_cast<std::uint8_t>(0x80 | opcode));
  if (n < 126) {
    f.push_back(static_cast<std::uint8_t>(0x80 | n));
  } else if (n < 65536) {
    f.push_back(0x80 | 126);
    f.push_back(static_cast<std::uint8_t>(n >> 8));
    f.push_back(static_cast<std::uint8_t>(n));
  } else {
    f.push_back(0x80 | 127);
    for (int i = 7; i >= 0; --i) f.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(n) >> (8 * i)));
  }
  const std::uint8_t mask[4] = {0x5a, 0x17, 0xc3, 0x3e};
  f.insert(f.end(), mask, mask + 4);
  for (std::size_t i = 0; i < n; ++i) f.push_back(p[i] ^ mask[i % 4]);
  if (::send(fd_, f.data(), f.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(f.size())) closed_ = true;
}

void WsClient::send_text(const std::string& s) {
  send_frame(0x1, reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

bool WsClient::read(std::vector<std::uint8_t>& out, bool& binary, int timeout_ms) {
  out.clear();
  bool first = true;
  for (;;) {
    if (!fill(2, timeout_ms)) return false;
    const std::uint8_t b0 = buf_[0], b1 = buf_[1];
    std::size_t hdr = 2;
    std::uint64_t len = b1 & 0x7f;
    if (len == 126) {
      if (!fill(4, timeout_ms)) return false;
      len = (std::uint64_t{buf_[2]} << 8) | buf_[3];
      hdr = 4;
    } else if (len == 127) {
      if (!fill(10, timeout_ms)) return false;
      len = 0;
      for (int i = 0; i < 8; ++i) len = (len << 8) | buf_[2 + static_cast<std::size_t>(i)];
      hdr = 10;
    }
    if (b1 & 0x80) throw std::runtime_error("the server masked a frame");
    if (!fill(hdr + len, timeout_ms)) return false;
    const std::uint8_t op = b0 & 0x0f;
    const std::uint8_t* p = buf_.data() + hdr;
    if (op == 0x9) {
      send_frame(0xA, p, len);
    } else if (op == 0x8) {
      closed_ = true;
      return false;
    } else if (op == 0x1 || op == 0x2 || op == 0x0) {
      if (first && op != 0x0) binary = op == 0x2;
      first = false;
      out.insert(out.end(), p, p + len);
    }
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(hdr + len));
    if ((b0 & 0x80) && (op == 0x0 || op == 0x1 || op == 0x2)) return true;
  }
}

bool parse_message_data(const std::vector<std::uint8_t>& msg, MessageData& out) {
  if (msg.size() < 13 || msg[0] != 0x01) return false;
  std::memcpy(&out.subscription, msg.data() + 1, 4);
  std::memcpy(&out.log_ns, msg.data() + 5, 8);
  out.data = msg.data() + 13;
  out.size = msg.size() - 13;
  return true;
}

}  // namespace att::tools
