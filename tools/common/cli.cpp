#include "tools/common/cli.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <exception>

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
