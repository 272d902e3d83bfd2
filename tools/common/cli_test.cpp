#include "tools/common/cli.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace att::tools {
namespace {

// Runs ArgCursor over words (words[0] is the subcommand) and returns what f read.
struct Argv {
  explicit Argv(std::vector<std::string> w) : words(std::move(w)) {
    for (auto& s : words) ptrs.push_back(s.data());
  }
  int argc() const { return static_cast<int>(ptrs.size()); }
  char** argv() { return ptrs.data(); }
  std::vector<std::string> words;
  std::vector<char*> ptrs;
};

std::string error_of(std::vector<std::string> words, bool (*read)(ArgCursor&)) {
  Argv a(std::move(words));
  ArgCursor args(a.argc(), a.argv());
  try {
    while (args.next()) read(args);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ArgCursor, ReadsOptionsAndValuesInOrder) {
  Argv a({"cmd", "--out", "f.csv", "--json", "--trees", "12", "--rate", "2.5e-1", "--seed", "18446744073709551615",
          "--scans", "3-700", "--first", "-4"});
  ArgCursor args(a.argc(), a.argv());
  std::string out;
  bool json = false;
  int trees = 0;
  double rate = 0;
  unsigned long long seed = 0;
  std::pair<long, long> scans;
  long first = 0;
  while (args.next()) {
    if (args.is("--out")) out = args.value();
    else if (args.is("--json")) json = true;
    else if (args.is("--trees")) trees = args.integer();
    else if (args.is("--rate")) rate = args.real();
    else if (args.is("--seed")) seed = args.u64();
    else if (args.is("--scans")) scans = args.range();
    else if (args.is("--first")) first = args.whole();
    else FAIL() << "unexpected " << args.option();
  }
  EXPECT_EQ(out, "f.csv");
  EXPECT_TRUE(json);
  EXPECT_EQ(trees, 12);
  EXPECT_DOUBLE_EQ(rate, 0.25);
  EXPECT_EQ(seed, 18446744073709551615ull);
  EXPECT_EQ(scans, std::make_pair(3L, 700L));
  EXPECT_EQ(first, -4);
}

TEST(ArgCursor, MissingValueNamesTheOption) {
  EXPECT_EQ(error_of({"cmd", "--out"}, [](ArgCursor& a) { return !a.value().empty(); }), "option --out needs a value");
  EXPECT_EQ(error_of({"cmd", "--trees"}, [](ArgCursor& a) { return a.integer() > 0; }), "option --trees needs a value");
}

TEST(ArgCursor, BadNumbersNameTheOption) {
  auto real = [](ArgCursor& a) { return a.real() > 0; };
  auto integer = [](ArgCursor& a) { return a.integer() > 0; };
  auto u64 = [](ArgCursor& a) { return a.u64() > 0; };
  EXPECT_EQ(error_of({"cmd", "--rate", "fast"}, real), "option --rate: 'fast' is not a number");
  EXPECT_EQ(error_of({"cmd", "--rate", "1.5x"}, real), "option --rate: '1.5x' is not a number");
  EXPECT_EQ(error_of({"cmd", "--rate", ""}, real), "option --rate: '' is not a number");
  EXPECT_EQ(error_of({"cmd", "--rate", "1e999"}, real), "option --rate: '1e999' is out of range");
  EXPECT_EQ(error_of({"cmd", "--trees", "2.5"}, integer), "option --trees: '2.5' is not a whole number");
  EXPECT_EQ(error_of({"cmd", "--trees", "9999999999"}, integer), "option --trees: '9999999999' is out of range");
  EXPECT_EQ(error_of({"cmd", "--seed", "-1"}, u64), "option --seed: '-1' is not a whole number >= 0");
}

TEST(ArgCursor, RangeNeedsADash) {
  auto range = [](ArgCursor& a) { return a.range().first >= 0; };
  EXPECT_EQ(error_of({"cmd", "--scans", "700"}, range), "--scans: expected A-B, got '700'");
  EXPECT_EQ(error_of({"cmd", "--scans", "a-7"}, range), "option --scans: 'a' is not a whole number");
}

}  // namespace
}  // namespace att::tools
