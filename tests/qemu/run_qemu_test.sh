#!/usr/bin/env bash
# The qemu SocketCAN test: boots Debian's own kernel (linux-image-<abi>-amd64, which has
# the can / can-raw / can-dev / vcan modules; NOT the cloud kernel) under qemu TCG with a
# small initramfs holding the statically linked CANopen test, and checks the serial
# console for "CANTEST PASS" and "TEST_EXIT=0".
#   run_qemu_test.sh --cache DIR --bin canopen_vm_test [--timeout S] [--keep-log FILE]
# Exit: 0 pass, 1 fail, 77 skip (qemu / busybox / the kernel package not available; the
# reason is printed). The kernel .deb (~70 MB) is downloaded once into DIR.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache="" bin="" timeout_s=240
while (($#)); do
  case $1 in
    --cache) cache=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "run_qemu_test: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$cache" && -x "$bin" ]] || { echo "run_qemu_test: need --cache DIR and --bin EXECUTABLE" >&2; exit 2; }
skip() { echo "SKIP: $*"; exit 77; }
t0=$(date +%s.%N)
since() { awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}'; }

command -v qemu-system-x86_64 >/dev/null || skip "qemu-system-x86_64 not installed (tools/setup.sh installs qemu-system-x86)"
[[ -x /bin/busybox ]] || command -v busybox >/dev/null || skip "busybox-static not installed"
for t in cpio gzip dpkg-deb apt-cache; do command -v $t >/dev/null || skip "$t not installed"; done

mkdir -p "$cache"
# The ABI (-58) changes with security updates: resolve it from the metapackage (cached
# for a day; apt-cache takes seconds on a loaded machine).
resolved="$cache/kernel-package"
if [[ -s "$resolved" && -n $(find "$resolved" -mmin -1440 2>/dev/null) ]]; then
  pkg=$(cat "$resolved")
else
  pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
  [[ -n "$pkg" ]] && echo "$pkg" >"$resolved"
fi
[[ -n "$pkg" ]] || skip "cannot resolve linux-image-amd64 (apt-get update has not run?)"
abi=${pkg#linux-image-}
deb=$(ls "$cache"/"${pkg}"_*.deb 2>/dev/null | head -n 1)
if [[ -z "$deb" ]]; then
  echo "run_qemu_test: downloading $pkg into $cache" >&2
  (cd "$cache" && apt-get download "$pkg" >"$cache/download.log" 2>&1) ||
    skip "apt-get download $pkg failed: $(tail -n 1 "$cache/download.log")"
  deb=$(ls "$cache"/"${pkg}"_*.deb 2>/dev/null | head -n 1)
  [[ -n "$deb" ]] || skip "apt-get download $pkg gave no .deb"
fi
kdir="$cache/kpkg-$abi"
if [[ ! -f "$kdir/.done" ]]; then
  rm -rf "$kdir" && mkdir -p "$kdir"
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$kdir" --wildcards \
    './boot/vmlinuz-*' './lib/modules/*/kernel/net/can/*' \
    './lib/modules/*/kernel/drivers/net/can/vcan.ko*' './lib/modules/*/kernel/drivers/net/can/dev/*' ||
    { echo "CANTEST FAIL: cannot extract $deb"; exit 1; }
  touch "$kdir/.done"
fi
kernel=$(ls "$kdir"/boot/vmlinuz-* | head -n 1)
echo "run_qemu_test: kernel $kernel ready after $(since) s" >&2

initrd="$cache/canopen-test.cpio.gz"
dyn=()
if command -v candump >/dev/null; then dyn=(--dynamic "$(command -v candump)"); fi
"$here/build_initramfs.sh" "$initrd" "$kdir/lib/modules" "$here/init.sh" "$here/test.sh" --static "$bin" "${dyn[@]}" ||
  { echo "CANTEST FAIL: initramfs build failed"; exit 1; }
echo "run_qemu_test: initramfs ready after $(since) s; booting qemu (TCG)" >&2

log="$cache/console.log"
tb=$(date +%s.%N)
timeout "$timeout_s" qemu-system-x86_64 -accel tcg -m 256 -smp 1 -nographic -no-reboot \
  -kernel "$kernel" -initrd "$initrd" -append "console=ttyS0 quiet panic=-1 loglevel=3" \
  </dev/null >"$log" 2>"$cache/qemu.stderr"
qrc=$?
boot_s=$(awk -v a="$tb" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}')
tr -d '\r' <"$log" | grep -v '^\s*$' | sed 's/^/  guest| /'
echo "run_qemu_test: qemu exit $qrc, guest run ${boot_s} s wall, total $(since) s"
if grep -q "CANTEST PASS" "$log" && grep -q "TEST_EXIT=0" "$log"; then
  echo "PASS"
  exit 0
fi
if ((qrc == 124)); then echo "CANTEST FAIL: qemu timed out after ${timeout_s} s"; exit 1; fi
if ! grep -q "INIT:" "$log"; then
  # The guest never reached /init: qemu itself could not run here.
  if ((qrc != 0)); then skip "qemu could not run: $(head -c 300 "$cache/qemu.stderr")"; fi
  echo "CANTEST FAIL: guest did not reach /init"; exit 1
fi
echo "CANTEST FAIL: see the guest output above"
exit 1
