// libFuzzer harness: the MCAP reader (drivers/mcap), what replay opens on recordings from
// other robots. The input is a whole file (in memory, through memfd): opened (magic,
// header, footer, summary) and scanned for every message; only att::mcap::Error may come
// out, limits kept small so a length field cannot make it allocate much: anything else
// is a finding.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "drivers/mcap/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = ::memfd_create("fuzz.mcap", MFD_CLOEXEC);
  if (fd < 0) return 0;
  for (std::size_t at = 0; at < size;) {
    const ssize_t n = ::write(fd, data + at, size - at);
    if (n <= 0) break;
    at += static_cast<std::size_t>(n);
  }
  try {
    att::mcap::ReaderOptions o;
    o.max_record_bytes = 1 << 20;
    o.max_uncompressed_bytes = 4 << 20;
    att::mcap::Reader r("/proc/self/fd/" + std::to_string(fd), o);
    std::uint64_t n = 0;
    att::mcap::ScanResult res = r.read_messages([&](const att::mcap::Message& m) {
      if (m.channel == nullptr || m.data.size() > size) std::abort();
      ++n;
    });
    if (res.messages != n || res.stopped_at > size) std::abort();
    if (!res.complete && res.reason.empty()) std::abort();
  } catch (const att::mcap::Error&) {
  }
  ::close(fd);
  return 0;
}
