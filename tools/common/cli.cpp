#include "tools/common/cli.hpp"

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace att::tools {

int dispatch(const char* prog, const char* description, const std::vector<Subcommand>& cmds, int argc,
             char** argv) {
  auto usage = [&](FILE* f) {
    std::fprintf(f, "usage: %s COMMAND [OPTIONS]\n\n%s\n\ncommands:\n", prog, description);
    for (const auto& c : cmds) std::fprintf(f, "  %-12s %s\n", c.name, c.summary);
    std::fprintf(f, "\n'%s COMMAND --help' describes a command's options.\n", prog);
  };
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage(stdout);
    return 0;
  }
  for (const auto& c : cmds) {
    if (std::strcmp(argv[1], c.name) == 0) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s %s: error: %s\n", prog, c.name, e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "%s: error: unknown command '%s' (try --help)\n", prog, argv[1]);
  return 2;
}

std::string ArgCursor::value() {
  if (i_ + 1 >= argc_) throw std::invalid_argument("option " + opt_ + " needs a value");
  return argv_[++i_];
}

std::pair<long, long> ArgCursor::range() {
  const std::string r = value();
  const auto dash = r.find('-');
  if (dash == std::string::npos) throw std::invalid_argument(opt_ + ": expected A-B, got '" + r + "'");
  return {parse_long(opt_, r.substr(0, dash)), parse_long(opt_, r.substr(dash + 1))};
}

namespace {

// strtod / strtol / strtoull over all of text; what = "a number" / "a whole number".
template <class T, class F>
T parse_all(const std::string& option, const std::string& text, const char* what, F conv) {
  const char* b = text.c_str();
  char* end = nullptr;
  errno = 0;
  const T v = conv(b, &end);
  if (text.empty() || end == b || *end != '\0' || std::isspace(static_cast<unsigned char>(*b)))
    throw std::invalid_argument("option " + option + ": '" + text + "' is not " + what);
  if (errno == ERANGE) throw std::invalid_argument("option " + option + ": '" + text + "' is out of range");
  return v;
}

}  // namespace

double ArgCursor::parse_real(const std::string& option, const std::string& text) {
  return parse_all<double>(option, text, "a number", [](const char* s, char** e) { return std::strtod(s, e); });
}

long ArgCursor::parse_long(const std::string& option, const std::string& text) {
  return parse_all<long>(option, text, "a whole number", [](const char* s, char** e) { return std::strtol(s, e, 10); });
}

int ArgCursor::parse_int(const std::string& option, const std::string& text) {
  const long v = parse_long(option, text);
  if (v < INT_MIN || v > INT_MAX) throw std::invalid_argument("option " + option + ": '" + text + "' is out of range");
  return static_cast<int>(v);
}

unsigned long long ArgCursor::parse_u64(const std::string& option, const std::string& text) {
  if (text.find('-') != std::string::npos)
    throw std::invalid_argument("option " + option + ": '" + text + "' is not a whole number >= 0");
  return parse_all<unsigned long long>(option, text, "a whole number >= 0",
                                       [](const char* s, char** e) { return std::strtoull(s, e, 10); });
}

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total) {
  const char* env = std::getenv("ATT_PROGRESS");
  enabled_ = (env && *env == '1') || isatty(STDERR_FILENO);
}

void Progress::update(std::size_t done) {
  if (!enabled_ || total_ == 0) return;
  const int pct = static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total_));
  if (pct == last_pct_) return;
  last_pct_ = pct;
  std::fprintf(stderr, "\r%s %3d%% (%zu/%zu)", label_.c_str(), pct, done, total_);
  std::fflush(stderr);
}

void Progress::done() {
  if (enabled_ && last_pct_ >= 0) std::fprintf(stderr, "\n");
}

}  // namespace att::tools
