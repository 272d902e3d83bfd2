#!/usr/bin/env bash
# Makes docs/img/liveview-demo.png: what the Foxglove live view shows for the demo when
# Alice points at the picture, drawn by liveview-snapshot from the live view's channels
# of `attentiond --fake` (the demo scenario, real time). Regenerate after a change to the
# scene or the channels:
#   tools/liveview/demo-picture.sh [BUILD_DIR] [AT_SECONDS]
# The run is real time, so the picture differs a little from run to run.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/ci}
at=${2:-10.6}
port=18766
sock=/tmp/liveview-picture-$$.sock
"$build/daemon/attentiond" --fake --quiet --log-level warn --socket "$sock" --foxglove 127.0.0.1:$port --duration 40 &
pid=$!
trap 'kill $pid 2>/dev/null || true' EXIT
mkdir -p "$root/docs/img"
"$build/tools/liveview/liveview-snapshot" --port $port --at "$at" --timeout 60 --out "$root/docs/img/liveview-demo.png"
