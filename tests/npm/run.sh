#!/usr/bin/env bash
# Driver of the npm ctests (tests/npm.cmake):
#   run.sh schemas                 drivers/ros2msg/schemas.inc is what the .msg files give
#   run.sh dds                     drivers/dds/ros2_types.idl and type_hashes.inc likewise
#   run.sh write FIXTURES DIR      our CDR samples and MCAP files
#   run.sh judge FIXTURES DIR      the JavaScript libraries judge them, write theirs
#   run.sh check FIXTURES DIR      we read theirs
#   run.sh ddswrite FIXTURES DIR   the bytes Cyclone writes for every DDS type (npm_dds_fixtures, in a netns)
#   run.sh ddsjudge DIR            rosmsg2-serialization judges them, writes theirs (dds_check.js)
#   run.sh ddsread FIXTURES DIR    Cyclone reads theirs
#   run.sh liveview ATTENTIOND DIR Foxglove's client against the live view (liveview.js)
#   run.sh record ATTENTIOND DIR   recording and replay judged by them (record_check.js)
# Needs tests/npm/node_modules (tools/setup.d/npm.sh: npm ci); no network.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
need_modules() {
  command -v node >/dev/null || { echo "run.sh: node is not installed (tools/setup.sh installs it)" >&2; exit 1; }
  [[ -d "$here/node_modules/@mcap/core" ]] ||
    { echo "run.sh: $here/node_modules is missing: run tools/setup.sh (npm ci from the lockfile)" >&2; exit 1; }
}
case "${1:-}" in
  schemas) need_modules; node "$here/gen_schemas.js" --check ;;
  dds) need_modules; node "$here/gen_dds.js" --check ;;
  write) rm -rf "$3"; mkdir -p "$3"; "$2" write "$3" ;;
  judge) need_modules; node "$here/check.js" "$3" ;;
  check) "$2" check "$3" ;;
  ddswrite) rm -rf "$3"; mkdir -p "$3"; "$here/../dds/netns.sh" "$2" write "$3" ;;
  ddsjudge) need_modules; node "$here/dds_check.js" "$2" ;;
  ddsread) "$here/../dds/netns.sh" "$2" check "$3" ;;
  liveview) need_modules; node "$here/liveview.js" "$2" "$3" ;;
  record) need_modules; rm -rf "$3"; node "$here/record_check.js" "$2" "$3" && rm -rf "$3" ;;
  *) echo "usage: run.sh schemas | dds | write|judge|check FIXTURES DIR | ddswrite|ddsread FIXTURES DIR | ddsjudge DIR | liveview|record ATTENTIOND DIR" >&2; exit 2 ;;
esac
