#pragma once
// Small helpers every tool uses: subcommand dispatch, progress on stderr, errors.
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace att::tools {

struct Subcommand {
  const char* name;
  const char* summary;
  std::function<int(int argc, char** argv)> run;  ///< argv[0] is the subcommand name
};

/// Dispatches argv[1] to a subcommand; prints usage for --help / no args.
/// Exceptions from a subcommand become "PROG: error: what" and exit code 1.
int dispatch(const char* prog, const char* description, const std::vector<Subcommand>& cmds, int argc,
             char** argv);

/// Progress on stderr ("\rlabel 42% (n/N)"), only if stderr is a terminal or
/// ATT_PROGRESS=1; a final newline on done().
class Progress {
 public:
  Progress(std::string label, std::size_t total);
  void update(std::size_t done);
  void done();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  int last_pct_ = -1;
};

}  // namespace att::tools
