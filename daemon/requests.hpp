#pragma once
// Requests from inside the daemon (the sinks: the Foxglove parameter panel, a ROS 2
// look-at topic) to the command server's operations, so that they go through exactly the
// validation and the code of a socket client's request (docs/protocol.md). Any thread
// may submit; the server thread answers, in order, on its next pass (it is woken by the
// doorbell it already waits on). Bounded: a full channel refuses at once (submit()
// returns false) rather than queueing without end. Not for a real-time thread: submit
// takes a mutex and the reply runs on the server thread.
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <string>

#include "daemon/queue.hpp"

namespace att::daemon {

class RequestChannel {
 public:
  struct Request {
    std::string line;                          ///< one request line, as a socket client sends it
    std::function<void(std::string)> reply;    ///< gets the response line (server thread)
  };

  explicit RequestChannel(std::size_t depth = 64) : depth_(depth) {}
  /// Where the server waits; set before the threads start.
  void set_bell(Doorbell* bell) { bell_ = bell; }

  /// Queues a request; false (and nothing queued) when `depth` requests are waiting.
  bool submit(std::string line, std::function<void(std::string)> reply) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (pending_.size() >= depth_) {
        ++refused_;
        return false;
      }
      pending_.push_back({std::move(line), std::move(reply)});
    }
    if (bell_) bell_->ring();
    return true;
  }

  /// Server thread: hands every waiting request to f, oldest first.
  void drain(const std::function<void(Request&)>& f) {
    std::deque<Request> batch;
    {
      std::lock_guard<std::mutex> lock(mu_);
      batch.swap(pending_);
    }
    for (Request& r : batch) f(r);
  }

  std::size_t refused() const {
    std::lock_guard<std::mutex> lock(mu_);
    return refused_;
  }

 private:
  std::size_t depth_;
  Doorbell* bell_ = nullptr;
  mutable std::mutex mu_;
  std::deque<Request> pending_;
  std::size_t refused_ = 0;
};

}  // namespace att::daemon
