#pragma once
// Every test that starts DDS runs in a network namespace with only `lo`
// (tests/dds/netns.sh) and with the loopback-only Cyclone configuration: this check makes
// a test fail, before any DDS entity exists, if it was started outside such a namespace.
#include <net/if.h>

#include <string>

namespace att::testing {
/// The interfaces of this process's network namespace other than lo ("" if none).
inline std::string non_loopback_interfaces() {
  std::string others;
  struct if_nameindex* ifs = ::if_nameindex();
  if (!ifs) return "(if_nameindex failed)";
  for (struct if_nameindex* i = ifs; i->if_index != 0; ++i)
    if (std::string(i->if_name) != "lo") others += std::string(i->if_name) + " ";
  if_freenameindex(ifs);
  return others;
}
inline std::string loopback_config() { return std::string(ATT_SOURCE_ROOT) + "/config/dds/cyclonedds-loopback.xml"; }
}  // namespace att::testing
