#pragma once
// A minimal WebSocket client (RFC 6455) for the live-view tools: connect, the opening
// handshake with the foxglove.websocket.v1 subprotocol, masked text frames out, whole
// messages in (continuations joined, pings answered). Plain POSIX sockets: the tools do
// not need Boost.Beast (the daemon's one Beast translation unit stays the only one) and
// it is an independent reading of the protocol.
#include <cstdint>
#include <string>
#include <vector>

namespace att::tools {

class WsClient {
 public:
  /// Connects to host:port (IPv4) and upgrades; throws std::runtime_error with the reason.
  WsClient(const std::string& host, int port, const std::string& subprotocol = "foxglove.websocket.v1");
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  void send_text(const std::string& s);
  /// One whole message; false on timeout (timeout_ms) or when the server closed.
  bool read(std::vector<std::uint8_t>& out, bool& binary, int timeout_ms);
  bool closed() const { return closed_; }

 private:
  void send_frame(std::uint8_t opcode, const std::uint8_t* p, std::size_t n);
  bool fill(std::size_t need, int timeout_ms);
  int fd_ = -1;
  std::vector<std::uint8_t> buf_;
  bool closed_ = false;
};

/// A foxglove.websocket.v1 message-data frame: subscription id, log time (ns), payload.
struct MessageData {
  std::uint32_t subscription = 0;
  std::uint64_t log_ns = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};
/// false if `msg` is not a message-data frame.
bool parse_message_data(const std::vector<std::uint8_t>& msg, MessageData& out);

}  // namespace att::tools
