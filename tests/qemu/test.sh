#!/bin/sh
# /test.sh inside the guest: candump (if present) records the bus while the static
# CANopen test runs; the first frames of the log are printed for the record.
if [ -x /bin/candump ]; then
  candump -L vcan0 > /tmp/candump.log 2>&1 &
  dump=$!
fi
/bin/canopen_vm_test vcan0
rc=$?
if [ -n "$dump" ]; then
  kill "$dump" 2>/dev/null
  echo "CANDUMP: $(wc -l < /tmp/candump.log) frames; first 24:"
  head -n 24 /tmp/candump.log
fi
exit $rc
