// libFuzzer harness: the MCAP reader (drivers/mcap), what replay opens on recordings from
// other robots. The input is a whole file (in memory, through memfd): opened (magic,
// header, footer, summary) and scanned for every message; only att::mcap::Error may come
// out, limits kept small so a length field cannot make it allocate much, and no
// descriptor may stay open: anything else is a finding.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "tests/fuzz/memfd.hpp"
#include "drivers/mcap/mcap.hpp"

namespace {

void read_all(const std::uint8_t* data, std::size_t size) {
  const att::fuzz::MemFile file(data, size, "fuzz.mcap");
  if (!file.ok()) return;
  try {
    att::mcap::ReaderOptions o;
    o.max_record_bytes = 1 << 20;
    o.max_uncompressed_bytes = 4 << 20;
    att::mcap::Reader r(file.path(), o);
    std::uint64_t n = 0;
    att::mcap::ScanResult res = r.read_messages([&](const att::mcap::Message& m) {
      if (m.channel == nullptr || m.data.size() > size) std::abort();
      ++n;
    });
    if (res.messages != n || res.stopped_at > size) std::abort();
    if (!res.complete && res.reason.empty()) std::abort();
  } catch (const att::mcap::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const att::fuzz::FdLeakCheck fds;
  read_all(data, size);
  if (fds.leaked()) std::abort();  // a rejected file must not leave its descriptor open
  return 0;
}
