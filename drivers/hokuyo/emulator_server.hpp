#pragma once
// Serves a ScipEmulator over TCP (one client at a time, loopback by default) or over a
// pseudo-terminal (the way a USB CDC-ACM scanner appears), in a background thread.
// Each connection gets a fresh emulator (a sensor power-cycles when re-plugged).
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "drivers/hokuyo/scip_emulator.hpp"

namespace att::drivers::hokuyo {

class EmulatorServer {
 public:
  using Factory = std::function<std::unique_ptr<ScipEmulator>()>;
  explicit EmulatorServer(Factory factory);
  ~EmulatorServer();

  /// Listens on address:port (port 0 = any free port; see port()). Throws on failure.
  void start_tcp(const std::string& address = "127.0.0.1", int port = 0);
  /// Opens a pty; the slave's path is pty_path() (and a symlink at link_path if given).
  void start_pty(const std::string& link_path = {});
  void stop();
  int port() const { return port_; }
  const std::string& pty_path() const { return pty_path_; }
  std::uint64_t connections() const { return connections_.load(); }
  std::uint64_t scans_sent() const { return scans_.load(); }
  /// Closes the current client's connection now (as if the cable was pulled).
  void kick() { kick_ = true; }
  // Faults while running (the fault campaign): applied by the session thread within
  // one loop (<= 20 ms). They stay for later connections until changed.
  /// New fault settings for the current and later emulators.
  void set_faults(const EmulatorFaults& f);
  /// The sensor clock jumps by delta_ms (negative: back in time), once.
  void jump_clock(double delta_ms);
  /// Unplugged: the current connection is cut in the middle of its next scan, and new
  /// connections are closed at once, until set_unplugged(false).
  void set_unplugged(bool u) { unplugged_ = u; }
  /// Steady-clock time (s) at which the session last put a fault into effect: the first
  /// output a set_faults() setting shaped (ScipEmulator::fault_output_s: babble, a garbled
  /// scan, the first scan a stall withholds), a jump_clock applied, or the connection cut
  /// for set_unplugged; 0 before any. A fault asked for takes effect at the next scan, up to
  /// a scan period (plus one 20 ms loop) later: the fault campaign measures detection from here.
  double fault_effect_s() const { return effect_s_.load(); }

 private:
  void serve_tcp();
  void serve_pty();
  /// Runs one session on fd until the peer leaves, a fault drops it, or stop.
  void session(int fd, bool is_pty);

  Factory factory_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, kick_{false}, unplugged_{false};
  std::mutex control_m_;
  std::optional<EmulatorFaults> faults_;  ///< set_faults (kept for new sessions)
  bool faults_changed_ = false;
  double clock_jump_ms_ = 0;              ///< pending jump_clock
  int listen_fd_ = -1, pty_master_ = -1, pty_slave_ = -1;
  int port_ = 0;
  std::string pty_path_, link_path_;
  std::atomic<std::uint64_t> connections_{0}, scans_{0};
  std::atomic<double> effect_s_{0};
};

}  // namespace att::drivers::hokuyo
