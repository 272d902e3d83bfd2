#!/usr/bin/env bash
# Installs the Debian 12 packages attentiond needs to build, test and run.
# Idempotent: installs only what is missing. Needs root (or sudo).
set -euo pipefail
PKGS=(build-essential cmake ninja-build ccache pkg-config git
      libeigen3-dev libopencv-dev opencv-data libpcl-dev libspdlog-dev libfmt-dev
      libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev libboost-dev
      nlohmann-json3-dev libcli11-dev systemd can-utils)
# Optional extras for the hardware tests (qemu CAN test) are added by tools/setup.d/*.list
here=$(cd "$(dirname "$0")" && pwd)
if compgen -G "$here/setup.d/*.list" >/dev/null; then
  while read -r p; do [[ -n "$p" && "$p" != \#* ]] && PKGS+=("$p"); done < <(cat "$here"/setup.d/*.list)
fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PKGS[@]} packages present" >&2
else
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO=sudo
  echo "setup: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
# Steps beyond Debian packages (the pinned npm modules of tests/npm): tools/setup.d/*.sh
for s in "$here"/setup.d/*.sh; do
  [[ -e "$s" ]] && bash "$s"
done
