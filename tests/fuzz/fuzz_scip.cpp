// libFuzzer harness: bytes from a SCIP 2.0 sensor (drivers/hokuyo/scip.hpp). The reply
// parser gets the input in pieces whose sizes the input's first bytes choose (the wire
// fragments arbitrarily), then every reply goes through the decoders the driver uses.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "drivers/hokuyo/scip.hpp"

using namespace att::drivers::hokuyo;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t piece = 1 + data[0] % 64;
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  ScipReplyParser parser(256, 64);
  std::vector<ScipReply> replies;
  TimestampUnwrapper unwrap;
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    parser.feed(bytes.substr(at, piece), replies);
    for (const ScipReply& r : replies) {
      if (r.lines.empty()) continue;
      (void)r.command();
      (void)scip_status(r);
      (void)parse_scan_request(r.echo());
      ScipScan scan;
      ScanRequest req;
      if (decode_scan(r, scan, &req) == ScipError::kNone) (void)unwrap.unwrap(scan.timestamp_ms);
      int bad = 0;
      (void)parse_params(parse_info(r, &bad));
      for (const std::string& l : r.lines) (void)scip_decode(l);
    }
    parser.recycle(replies);
  }
  return 0;
}
