#!/usr/bin/env bash
# The pinned JavaScript libraries of the npm checks (tests/npm: @foxglove/rosmsg*,
# @mcap/core, @mcap/support), installed from tests/npm/package-lock.json with `npm ci`
# (from the npm registry: the only network use; the tests themselves need none).
# Idempotent: reinstalls only when the lockfile changed. Run by tools/setup.sh.
set -euo pipefail
dir=$(cd "$(dirname "$0")/../../tests/npm" && pwd)
if ! command -v npm >/dev/null; then
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO=sudo
  echo "setup/npm: installing npm" >&2
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends npm >&2
fi
stamp="$dir/node_modules/.attentiond-lock.sha256"
want=$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
  echo "setup/npm: tests/npm modules current" >&2
  exit 0
fi
echo "setup/npm: npm ci in tests/npm" >&2
(cd "$dir" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error >&2)
echo "$want" > "$stamp"
