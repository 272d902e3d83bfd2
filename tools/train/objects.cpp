// Placeholder until the area's work lands; replaced by the real command.
#include <cstdio>
#include "tools/train/commands.hpp"
namespace att::train {
int objects(int, char**) { std::fprintf(stderr, "not built yet\n"); return 2; }
}
