// Placeholder until the area's work lands; replaced by the real command.
#include <cstdio>
#include "tools/eval/commands.hpp"
namespace att::eval {
int pointing(int, char**) { std::fprintf(stderr, "not built yet\n"); return 2; }
int gestures(int, char**) { std::fprintf(stderr, "not built yet\n"); return 2; }
}
