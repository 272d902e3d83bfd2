#!/usr/bin/env bash
# Builds the initramfs of the qemu CAN test.
#   build_initramfs.sh OUT.cpio.gz MODULES_ROOT INIT TEST_SH [--static BIN]... [--dynamic BIN]...
# MODULES_ROOT: an extracted lib/modules/<abi> tree; can, can-raw, can-dev and vcan are
# copied (decompressed if .ko.xz/.ko.zst). busybox-static provides the shell and tools
# (every applet as a symlink). --static binaries go to /bin as they are; --dynamic
# binaries (e.g. candump) go to /bin together with the shared libraries ldd lists.
set -euo pipefail
out=$1 modroot=$2 init=$3 testsh=$4
shift 4
busybox=$(command -v busybox || true)
[[ -x /bin/busybox ]] && busybox=/bin/busybox
[[ -n "$busybox" ]] || { echo "build_initramfs: busybox not found (apt-get install busybox-static)" >&2; exit 2; }
if ldd "$busybox" >/dev/null 2>&1; then
  echo "build_initramfs: $busybox is dynamically linked; need busybox-static" >&2; exit 2
fi
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,sbin,usr/bin,usr/sbin,proc,sys,dev,tmp,modules,lib,lib64,etc}
cp "$busybox" "$stage/bin/busybox"
# Only the applets init.sh / test.sh use (one fork each; the machine may be loaded).
for app in sh mount mkdir find insmod ip cut head uname echo cat wc kill sync poweroff sleep ls grep dmesg; do
  ln -s busybox "$stage/bin/$app"
done
for m in can can-raw can-dev vcan; do
  f=$(find "$modroot" \( -name "$m.ko" -o -name "$m.ko.xz" -o -name "$m.ko.zst" \) | head -n 1)
  [[ -n "$f" ]] || { echo "build_initramfs: module $m not found under $modroot" >&2; exit 2; }
  case "$f" in
    *.xz) xz -dc "$f" > "$stage/modules/$m.ko" ;;
    *.zst) zstd -qdc "$f" > "$stage/modules/$m.ko" ;;
    *) cp "$f" "$stage/modules/$m.ko" ;;
  esac
done
while (($#)); do
  kind=$1 bin=$2
  shift 2
  if [[ "$kind" == --static ]] && command -v strip >/dev/null; then
    strip -o "$stage/bin/$(basename "$bin")" "$bin"
  else
    cp "$bin" "$stage/bin/"
  fi
  if [[ "$kind" == --dynamic ]]; then
    for lib in $(ldd "$bin" | awk '/=> \//{print $3} /^[ \t]*\//{print $1}'); do
      mkdir -p "$stage$(dirname "$lib")"
      cp -L "$lib" "$stage$lib"
    done
  fi
done
cp "$init" "$stage/init"
cp "$testsh" "$stage/test.sh"
chmod +x "$stage/init" "$stage/test.sh"
(cd "$stage" && find . -print0 | cpio --null -o -H newc --quiet) | gzip -1 > "$out"
echo "build_initramfs: $out ($(du -h "$out" | cut -f1))" >&2
