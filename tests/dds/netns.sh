#!/bin/sh
# Runs a command in a new network namespace that has only the loopback interface, so
# that no DDS discovery or data can reach another interface (docs/ros2.md, "Tests").
#   tests/dds/netns.sh COMMAND [ARG...]
# Needs root (CI and the development machines run as root) and util-linux's unshare.
if [ $# -eq 0 ]; then echo "usage: netns.sh COMMAND [ARG...]" >&2; exit 2; fi
if ! command -v unshare >/dev/null 2>&1; then echo "netns.sh: unshare (util-linux) is not installed" >&2; exit 1; fi
exec unshare -n sh -c 'ip link set lo up || exit 1; exec "$@"' netns "$@"
