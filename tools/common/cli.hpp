#pragma once
// Small helpers every tool uses: subcommand dispatch, progress on stderr, errors.
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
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

/// A subcommand's arguments, one at a time (argv[0], the subcommand's name, is skipped):
///   for (tools::ArgCursor args(argc, argv); args.next();) {
///     if (args.is("--out")) out = args.value(); else if (args.is("--seed")) seed = args.u64(); ...
/// value() and the number readers take the argument after the current option and throw
/// std::invalid_argument naming the option: "option --seed needs a value", or
/// "option --seed: 'x' is not a whole number" (the whole text must parse).
class ArgCursor {
 public:
  ArgCursor(int argc, char** argv) : argc_(argc), argv_(argv) {}
  /// Moves to the next argument; false when there is none.
  bool next() {
    if (++i_ >= argc_) return false;
    opt_ = argv_[i_];
    return true;
  }
  const std::string& option() const { return opt_; }
  bool is(const char* name) const { return opt_ == name; }
  std::string value();
  double real() { return parse_real(opt_, value()); }
  int integer() { return parse_int(opt_, value()); }
  long whole() { return parse_long(opt_, value()); }
  unsigned long long u64() { return parse_u64(opt_, value()); }
  /// "A-B" -> {A, B} (scan ranges: --negative-scans 0-700).
  std::pair<long, long> range();

  /// text as a number for option (std::invalid_argument naming the option if it is not one).
  static double parse_real(const std::string& option, const std::string& text);
  static int parse_int(const std::string& option, const std::string& text);
  static long parse_long(const std::string& option, const std::string& text);
  static unsigned long long parse_u64(const std::string& option, const std::string& text);

 private:
  int argc_;
  char** argv_;
  int i_ = 0;
  std::string opt_;
};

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
