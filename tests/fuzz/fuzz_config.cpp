// libFuzzer harness: the daemon's configuration file (daemon/settings.hpp). The input is
// the YAML text; every section is read through the schema. A bad file must come out as
// a ConfigError (file:line: key: what) or yaml-cpp's own parse error (with its line):
// any other exception is a finding, since the daemon could not say where the file is wrong.
#include <cstdint>
#include <cstdlib>
#include <string>

#include <yaml-cpp/yaml.h>

#include "daemon/settings.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;
  }
  try {
    att::config::SchemaLog log;
    (void)att::daemon::read_settings(doc, "fuzz.yaml", &log);
  } catch (const att::config::ConfigError& e) {
    if (std::string(e.what()).find("fuzz.yaml") == std::string::npos) std::abort();  // names the file
  }
  return 0;
}
