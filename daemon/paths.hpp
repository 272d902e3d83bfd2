#pragma once
// Where the daemon finds its files (docs/architecture.md, "Files").
//
// Data (scenarios, models, assets; paths in the config relative to the data dir):
//   1. $ATTENTIOND_DATA_DIR, if set;
//   2. the source tree, if the running binary lives in this build tree (ATT_BINARY_DIR
//      at compile time): <source>;
//   3. <prefix>/share/attentiond next to the binary (<bindir>/../share/attentiond);
//   4. /usr/share/attentiond.
// In each directory the path is tried as written, without a leading "config/" (installed
// layout: config/scenarios -> share/attentiond/scenarios) and with one (source layout).
// The first directory containing the file wins. Absolute paths are used as they are;
// relative paths that exist from the current directory are used as they are too.
//
// Default config (no --config):
//   --fake: <source>/config/attentiond-fake.yaml in the build tree, else
//           /etc/attentiond/attentiond-fake.yaml;
//   else:   /etc/attentiond/attentiond.yaml (build tree: <source>/config/attentiond.yaml).
#include <string>
#include <vector>

namespace att::daemon {

/// Absolute path of the running executable ("" if unknown).
std::string executable_path();
/// True if the running binary is inside the build tree it was compiled in.
bool running_from_build_tree();
/// The data directories in search order (existing ones only).
std::vector<std::string> data_dirs();
/// Resolves a data file; returns "" if not found anywhere.
std::string find_data(const std::string& rel);
/// The default config file for the mode.
std::string default_config(bool fake);

}  // namespace att::daemon
