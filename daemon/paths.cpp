#include "daemon/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace att::daemon {

std::string executable_path() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

bool running_from_build_tree() {
#ifdef ATT_BINARY_DIR
  const std::string exe = executable_path();
  const std::string bin = fs::weakly_canonical(ATT_BINARY_DIR).string();
  return !exe.empty() && exe.rfind(bin + "/", 0) == 0;
#else
  return false;
#endif
}

std::vector<std::string> data_dirs() {
  std::vector<std::string> out;
  auto add = [&](const fs::path& p) {
    std::error_code ec;
    if (!p.empty() && fs::is_directory(p, ec)) out.push_back(fs::weakly_canonical(p, ec).string());
  };
  if (const char* env = std::getenv("ATTENTIOND_DATA_DIR")) add(env);
#ifdef ATT_SOURCE_ROOT
  if (running_from_build_tree()) add(fs::path(ATT_SOURCE_ROOT));
#endif
  const std::string exe = executable_path();
  if (!exe.empty()) add(fs::path(exe).parent_path().parent_path() / "share" / "attentiond");
  add("/usr/share/attentiond");
  return out;
}

std::string find_data(const std::string& rel) {
  std::error_code ec;
  if (rel.empty()) return {};
  if (fs::path(rel).is_absolute()) return fs::exists(rel, ec) ? rel : std::string();
  if (fs::exists(rel, ec)) return fs::absolute(rel, ec).string();
  // "config/scenarios/x.yaml" (source layout) is "scenarios/x.yaml" when installed
  const std::string short_rel = rel.rfind("config/", 0) == 0 ? rel.substr(7) : rel;
  for (const auto& d : data_dirs()) {
    for (const auto& r : {rel, short_rel, "config/" + rel}) {
      const fs::path p = fs::path(d) / r;
      if (fs::exists(p, ec)) return p.string();
    }
  }
  return {};
}

std::string default_config(bool fake) {
  const char* name = fake ? "attentiond-fake.yaml" : "attentiond.yaml";
#ifdef ATT_SOURCE_ROOT
  if (running_from_build_tree()) return (fs::path(ATT_SOURCE_ROOT) / "config" / name).string();
#endif
  return std::string("/etc/attentiond/") + name;
}

}  // namespace att::daemon
