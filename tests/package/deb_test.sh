#!/usr/bin/env bash
# The Debian package, built and installed the way an admin would (issue 18):
#   deb_test.sh BUILD_DIR
# builds the .deb with cpack from BUILD_DIR, checks its control data (conffiles, no
# lintian errors), installs it with dpkg into a throwaway root (--root, maintainer
# scripts chrootless with DPKG_ROOT), runs the installed attentiond --version and
# --check-config on both shipped configs there, checks that the user exists and that
# nothing was enabled, then purges it and checks that nothing of it is left.
set -euo pipefail
build=$(cd "$1" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "deb_test: $*" >&2; exit 1; }

cpack --config "$build/CPackConfig.cmake" -B "$work/out" >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log" >&2; fail "cpack failed"; }
deb=$(ls "$work"/out/attentiond_*.deb 2>/dev/null | head -1)
[[ -n "$deb" ]] || fail "cpack made no attentiond_*.deb"
echo "deb_test: built $(basename "$deb") ($(du -h "$deb" | cut -f1))"

[[ $(dpkg-deb -f "$deb" Package) == attentiond ]] || fail "Package is not attentiond"
dpkg-deb -f "$deb" Depends | grep -q 'libc6' || fail "Depends lacks the shared-library dependencies"
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles >"$work/conffiles"
for f in /etc/attentiond/attentiond.yaml /etc/attentiond/attentiond-fake.yaml; do
  grep -qx "$f" "$work/conffiles" || fail "$f is not a conffile"
done

if command -v lintian >/dev/null; then
  lintian --allow-root --no-tag-display-limit "$deb" >"$work/lintian.log" 2>&1 || true
  if grep -q '^E:' "$work/lintian.log"; then
    grep '^E:' "$work/lintian.log" >&2
    fail "lintian reports errors"
  fi
  echo "deb_test: lintian: no errors ($(grep -c '^W:' "$work/lintian.log" || true) warnings)"
else
  fail "lintian is not installed (tools/setup.sh installs it)"
fi

root=$work/root
mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates" "$root/var/lib/dpkg/triggers" "$root/etc"
touch "$root/var/lib/dpkg/status"
dpkg_r() { dpkg --root="$root" --force-script-chrootless --force-depends --log="$work/dpkg.log" "$@"; }
dpkg_r -i "$deb" >"$work/install.log" 2>&1 || { cat "$work/install.log" >&2; fail "dpkg -i failed"; }
grep -q '^attentiond:' "$root/etc/passwd" || fail "the attentiond user was not created"
grep -q '^attentiond:' "$root/etc/group" || fail "the attentiond group was not created"
"$root/usr/bin/attentiond" --version >"$work/version" || fail "installed attentiond --version failed"
grep -q "$(dpkg-deb -f "$deb" Version)" "$work/version" || fail "--version does not print the package version"
"$root/usr/bin/attentiond" --check-config --config "$root/etc/attentiond/attentiond-fake.yaml" >"$work/check.log" 2>&1 ||
  { cat "$work/check.log" >&2; fail "installed attentiond --check-config attentiond-fake.yaml failed"; }
# The robot config builds its CANopen bus: on a kernel without CAN (this machine, CI)
# the check gets as far as opening can0 and must fail for exactly that reason.
if ! "$root/usr/bin/attentiond" --check-config --config "$root/etc/attentiond/attentiond.yaml" >"$work/check.log" 2>&1; then
  if [[ -e /proc/net/can ]] || ! grep -q "cannot open a CAN_RAW socket" "$work/check.log"; then
    cat "$work/check.log" >&2
    fail "installed attentiond --check-config attentiond.yaml failed"
  fi
fi
[[ -x "$root/usr/bin/attentionctl" ]] || fail "attentionctl missing"
[[ -f "$root/lib/systemd/system/attentiond.service" ]] || fail "the service unit is missing"
[[ -f "$root/usr/lib/sysusers.d/attentiond.conf" ]] || fail "the sysusers entry is missing"
if find "$root/etc/systemd" -name 'attentiond*' 2>/dev/null | grep -q .; then fail "the package enabled a unit"; fi
echo "deb_test: installed into a throwaway root: user created, --version and --check-config pass, nothing enabled"

dpkg_r -P attentiond >"$work/purge.log" 2>&1 || { cat "$work/purge.log" >&2; fail "dpkg -P failed"; }
left=$(find "$root" -path "$root/var/lib/dpkg" -prune -o -path "$root/etc/passwd*" -prune -o -path "$root/etc/group*" \
  -prune -o -path "$root/etc/.pwd.lock" -prune -o -path "$root/etc/shadow*" -prune -o -path "$root/etc/gshadow*" -prune -o -type f -print | head -5)
[[ -z "$left" ]] || fail "files left after purge: $left"
echo "deb_test: purged: no file of the package left (the attentiond user stays, as Debian policy asks)"
