// libFuzzer harness: what a client writes on the command socket (daemon/server.hpp).
// The input is cut into lines as the server cuts them; each line goes through
// parse_request and, for the server's own ops, the topic list parsing. Every rejected
// line must name its error (code and message).
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "daemon/server.hpp"

using namespace att::daemon;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view in(reinterpret_cast<const char*>(data), size);
  while (!in.empty()) {
    const std::size_t nl = in.find('\n');
    std::string_view line = in.substr(0, nl);
    in = nl == std::string_view::npos ? std::string_view{} : in.substr(nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.size() > kMaxLineBytes) continue;
    const ParsedRequest r = parse_request(line);
    if (!r.error_code.empty()) {
      if (r.error_message.empty() || !r.op.empty()) std::abort();  // an error must say what
      (void)error_response(r.id, r.error_code, r.error_message);  // what the server sends back
      continue;
    }
    if (r.op == "subscribe" || r.op == "unsubscribe") {
      try {
        for (const std::size_t i : requested_topics(r.body)) {
          if (i >= kTopics.size()) std::abort();
        }
      } catch (const ApiError& e) {
        if (e.code() != "bad_args") std::abort();
        (void)error_response(r.id, e.code(), e.what());
      }
    }
    (void)dump_line({{"id", r.id}, {"ok", true}, {"result", r.body}});  // the id is echoed back
  }
  return 0;
}
