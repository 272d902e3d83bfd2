#pragma once
// Byte transports for SCIP sensors: TCP (Ethernet models, port 10940) and serial/USB
// CDC-ACM (termios). Blocking with explicit timeouts; not thread-safe (one owner).
#include <chrono>
#include <memory>
#include <string>
#include <string_view>

namespace att::drivers::hokuyo {

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  /// Opens the connection; false with a reason in err on failure.
  virtual bool open(std::string& err) = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  /// Writes everything or returns false (connection lost).
  virtual bool write_all(std::string_view bytes) = 0;
  /// Waits up to timeout for data. Returns bytes read (> 0), 0 on timeout, -1 when the
  /// connection is gone (EOF, reset, device unplugged).
  virtual long read_some(char* buf, std::size_t size, std::chrono::milliseconds timeout) = 0;
  virtual std::string describe() const = 0;
};

/// TCP client. host is a numeric address or a name resolved with getaddrinfo.
std::unique_ptr<ByteStream> make_tcp_stream(std::string host, int port);
/// Serial device (e.g. /dev/ttyACM0) in raw mode at the given baud rate.
std::unique_ptr<ByteStream> make_serial_stream(std::string device, int baud);

}  // namespace att::drivers::hokuyo
