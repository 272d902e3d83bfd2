#include "tools/common/proc.hpp"

#include <dirent.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

namespace att::tools {

std::map<int, ThreadTicks> thread_ticks(pid_t pid) {
  std::map<int, ThreadTicks> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream f(dir + "/" + e->d_name + "/stat");
    std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const auto l = s.find('('), r = s.rfind(')');
    if (l == std::string::npos || r == std::string::npos) continue;
    std::istringstream rest(s.substr(r + 2));
    std::string tok;
    long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> tok; ++i) {
      if (i == 14) utime = std::stoll(tok);
      if (i == 15) stime = std::stoll(tok);
    }
    out[std::atoi(e->d_name)] = {s.substr(l + 1, r - l - 1), utime + stime};
  }
  closedir(d);
  return out;
}

}  // namespace att::tools
