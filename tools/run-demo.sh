#!/usr/bin/env bash
# Sets up (Debian packages), builds attentiond and attentionctl, and runs the daemon on
# simulated hardware with the demo scenario, printing what it perceives (persons
# appearing / verified / lost, pointing and showing gestures, driver faults) as it
# happens. It stops by itself when the scenario ends (Ctrl-C stops it earlier).
#   tools/run-demo.sh [--scenario FILE] [other attentiond options]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
cmake --preset default -S "$root" >/dev/null
cmake --build "$root/build/default" -j2 --target attentiond attentionctl
sock=${ATTENTIOND_SOCKET:-/tmp/attentiond-demo.sock}
echo "demo: attentiond --fake --once (socket $sock; try: build/default/tools/attentionctl/attentionctl --socket $sock status)" >&2
exec "$root/build/default/daemon/attentiond" --fake --once --socket "$sock" --log-level warn "$@"
