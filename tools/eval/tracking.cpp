// Placeholder until the area's work lands; replaced by the real command.
#include <cstdio>
#include "tools/eval/commands.hpp"
namespace att::eval {
int track_bag(int, char**) { std::fprintf(stderr, "not built yet\n"); return 2; }
int tracking(int, char**) { std::fprintf(stderr, "not built yet\n"); return 2; }
}
