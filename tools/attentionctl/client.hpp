#pragma once
// Minimal blocking client of the attentiond protocol (docs/protocol.md): connect, read
// the greeting, send requests, read responses (event lines are handed to a callback).
#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace att::ctl {

class Client {
 public:
  /// Connects and reads the greeting. Throws std::runtime_error with the reason.
  explicit Client(const std::string& socket_path, std::chrono::milliseconds timeout = std::chrono::seconds(5));
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  const nlohmann::json& greeting() const { return greeting_; }
  /// Sends {"id": n, "op": op, ...args} and returns the response with that id. Events
  /// arriving meanwhile go to on_event (if set). Throws on timeout or disconnect.
  nlohmann::json request(const std::string& op, nlohmann::json args = nlohmann::json::object());
  /// Next line (response or event); nullopt on timeout. Throws on disconnect.
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout);
  std::function<void(const nlohmann::json&)> on_event;

 private:
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  int fd_ = -1;
  std::string buf_;
  nlohmann::json greeting_;
  std::chrono::milliseconds timeout_;
  long next_id_ = 1;
};

}  // namespace att::ctl
