// libFuzzer harness: simulator scenario files (drivers/sim/world.hpp load_scenario),
// which users write for their own rooms. The input is the file (through memfd). A bad
// scenario must come out as a ConfigError naming the file (syntax errors included),
// leaving no descriptor open.
#include <cstdint>
#include <cstdlib>
#include <string>

#include <yaml-cpp/yaml.h>

#include "tests/fuzz/memfd.hpp"
#include "config/src/reader.hpp"
#include "drivers/sim/world.hpp"

namespace {

void load(const std::uint8_t* data, std::size_t size) {
  const att::fuzz::MemFile file(data, size, "fuzz-scenario.yaml");
  if (!file.ok()) return;
  const std::string path = file.path();
  try {
    (void)att::sim::load_scenario(path);
  } catch (const att::config::ConfigError& e) {
    if (std::string(e.what()).find(path) == std::string::npos) std::abort();  // names the file
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const att::fuzz::FdLeakCheck fds;
  load(data, size);
  if (fds.leaked()) std::abort();  // nor leave the file open
  return 0;
}
