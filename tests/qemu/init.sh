#!/bin/sh
# /init of the CAN test initramfs (busybox): load the CAN modules, create vcan0, run
# /test.sh, print TEST_EXIT=<code> on the serial console, power off.
export PATH=/bin:/sbin:/usr/bin:/usr/sbin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev 2>/dev/null
mkdir -p /tmp && mount -t tmpfs tmp /tmp
echo "INIT: kernel $(uname -r), uptime $(cut -d' ' -f1 /proc/uptime) s"
for m in can can-raw can-dev vcan; do
  f=$(find /modules -name "$m.ko" | head -n 1)
  if [ -z "$f" ]; then echo "INIT: module $m.ko missing"; continue; fi
  insmod "$f" || echo "INIT: insmod $m failed"
done
ip link add dev vcan0 type vcan && ip link set vcan0 up
ip link show vcan0
sh /test.sh
rc=$?
echo "TEST_EXIT=$rc"
sync
poweroff -f
