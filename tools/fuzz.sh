#!/usr/bin/env bash
# Runs the libFuzzer harnesses (tests/fuzz/, docs/fuzzing.md) for a bounded time each,
# under ASan + UBSan (clang, the `fuzz` preset), and prints one CSV line per harness:
#   harness,seconds,executions,exec_per_s,edges,features,corpus,result
# on stdout (result: ok, interrupted, or hang/crash/leak/oom and the input); libFuzzer's
# own output goes to build/fuzz/logs/<harness>.log, progress to
# stderr. Exits non-zero, naming the harness and the input, if any harness finds a crash,
# a leak, a hang (> 10 s on one input) or runs out of memory (2 GiB).
#
#   tools/fuzz.sh [--seconds N] [--runs R] [--parallel P] [HARNESS...]
#     --seconds N    time per harness (default 60: the CI stage; hours for a campaign)
#     --runs R       stop a harness after R executions (a campaign: --runs 10000000
#                    --seconds 36000); whichever of the two comes first
#     --parallel P   harnesses at once (default 2, the machine's cores)
#     HARNESS        scip canopen request rosbag config scenario ros2msg mcap (default: all)
# The CSV's seconds column is the wall time the harness ran, exec_per_s is over it.
#
# The growing corpus of each harness is kept in build/fuzz/corpus/<harness> (seeded from
# the tree's seeds on the first run), findings in build/fuzz/findings/<harness>/. A
# finding becomes a regression test by copying its input to
# tests/fuzz/regressions/<harness>/ (ctest then runs it in every build).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
seconds=60
runs=
parallel=2
want=()
while (($#)); do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --parallel) parallel=$2; shift 2 ;;
    --help | -h) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) want+=("$1"); shift ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] || { echo "fuzz.sh: --seconds needs a positive integer" >&2; exit 2; }
[[ -z "$runs" || ( "$runs" =~ ^[0-9]+$ && "$runs" -gt 0 ) ]] || { echo "fuzz.sh: --runs needs a positive integer" >&2; exit 2; }

tools/setup.sh
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true
cmake --preset fuzz >/dev/null
list=build/fuzz/fuzz_harnesses.txt
mapfile -t all < <(cut -d' ' -f1 "$list")
((${#want[@]})) || want=("${all[@]}")
for h in "${want[@]}"; do
  grep -q "^$h " "$list" || { echo "fuzz.sh: no harness '$h' (have: ${all[*]})" >&2; exit 2; }
done
echo "fuzz.sh: building ${want[*]/#/fuzz_}" >&2
cmake --build --preset fuzz -j"${ATT_JOBS:-2}" --target "${want[@]/#/fuzz_}" >&2

mkdir -p build/fuzz/logs
run_one() {
  local h=$1 seeds corpus findings log rc
  seeds=$(grep "^$h " "$list" | cut -d' ' -f2-)
  corpus=build/fuzz/corpus/$h
  findings=build/fuzz/findings/$h
  log=build/fuzz/logs/$h.log
  mkdir -p "$corpus" "$findings"
  for s in $seeds; do
    if [[ -d "$s" ]]; then cp -n "$s"/* "$corpus"/ 2>/dev/null || true; else cp -n "$s" "$corpus"/; fi
  done
  rc=0
  local t0 elapsed
  t0=$(date +%s)
  # quarantine_size_mb=16 (ASan's default 256): a freed block stays poisoned until 16 MB
  # more have been freed (a use after free later than that is missed; the harnesses'
  # inputs free far less, except rosbag's largest decompressions); cycling through
  # 256 MB cost page faults on every input (10-20 % of the time of canopen, config,
  # scenario in perf) and 400-500 MB of RSS. malloc_context_size=5
  # (default 30): shorter allocation stacks in a report (replaying the input gives the
  # full one), less stack hashing per malloc. -reload=0: each harness has its own corpus,
  # nothing else writes to it.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:quarantine_size_mb=16:malloc_context_size=5 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build/fuzz/tests/fuzz_$h" -max_total_time="$seconds" ${runs:+-runs=$runs} -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -reload=0 -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" >"$log" 2>&1 || rc=$?
  elapsed=$(( $(date +%s) - t0 ))
  ((elapsed > 0)) || elapsed=1
  local execs edges ft units
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  edges=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  units=$(find "$corpus" -type f | wc -l)
  # result: ok, interrupted (SIGINT: libFuzzer exits 72 and prints its stats), or the
  # kind of finding and its input; slow-unit-* files (an input over 10 s, which on a
  # loaded machine can be the scheduler's doing) are no finding, -timeout is
  local result=ok artifact
  artifact=$(ls -t "$findings" 2>/dev/null | grep -E '^(crash|leak|timeout|oom)-' | head -1 || true)
  if grep -q 'ERROR: libFuzzer: timeout' "$log"; then result="hang $findings/$artifact"
  elif grep -q 'ERROR: LeakSanitizer' "$log"; then result="leak $findings/$artifact"
  elif grep -q -E 'ERROR: libFuzzer: (out-of-memory|malloc limit)' "$log"; then result="oom $findings/$artifact"
  elif grep -q -E 'ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer)|runtime error:|deadly signal' "$log"; then
    result="crash $findings/$artifact"
  elif ((rc == 72)); then result=interrupted; rc=0
  elif ((rc != 0)); then result="failed (exit $rc)"
  fi
  echo "$h,$elapsed,${execs:-0},$(( ${execs:-0} / elapsed )),${edges:-0},${ft:-0},$units,$result"
  echo "fuzz.sh: $h done: ${execs:-0} executions, $result (log $log)" >&2
  return $rc
}

echo "harness,seconds,executions,exec_per_s,edges,features,corpus,result"
failed=()
pids=()
names=()
for h in "${want[@]}"; do
  echo "fuzz.sh: fuzzing $h for $seconds s" >&2
  run_one "$h" &
  pids+=($!)
  names+=("$h")
  if ((${#pids[@]} >= parallel)); then
    wait "${pids[0]}" || failed+=("${names[0]}")
    pids=("${pids[@]:1}")
    names=("${names[@]:1}")
  fi
done
for i in "${!pids[@]}"; do wait "${pids[$i]}" || failed+=("${names[$i]}"); done
if ((${#failed[@]})); then
  echo "fuzz.sh: findings in ${failed[*]}: inputs in build/fuzz/findings/, logs in build/fuzz/logs/" >&2
  exit 1
fi
echo "fuzz.sh: no finding in ${want[*]}" >&2
