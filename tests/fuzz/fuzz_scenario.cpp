// libFuzzer harness: simulator scenario files (drivers/sim/world.hpp load_scenario),
// which users write for their own rooms. The input is the file (through memfd). A bad
// scenario must come out as a ConfigError naming the file (syntax errors included).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include <yaml-cpp/yaml.h>

#include "config/src/reader.hpp"
#include "drivers/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = ::memfd_create("fuzz-scenario.yaml", MFD_CLOEXEC);
  if (fd < 0) return 0;
  for (std::size_t at = 0; at < size;) {
    const ssize_t n = ::write(fd, data + at, size - at);
    if (n <= 0) break;
    at += static_cast<std::size_t>(n);
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  try {
    (void)att::sim::load_scenario(path);
  } catch (const att::config::ConfigError& e) {
    if (std::string(e.what()).find(path) == std::string::npos) std::abort();  // names the file
  }
  ::close(fd);
  return 0;
}
