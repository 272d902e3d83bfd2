#!/usr/bin/env bash
# Sets up, builds and runs every test (what CI runs, .ci/run):
#   1. the ci preset (RelWithDebInfo, -Werror): build everything, ctest;
#   2. the asan preset (ASan + UBSan, -Werror, no benchmarks): build, ctest without the
#      heavy evaluation tests (ctest label "heavy" or "eval");
#   3. the tsan preset: only the tests labelled "tsan" (the threaded queue code);
#   4. the fuzz preset (clang, libFuzzer, ASan+UBSan): every harness for
#      ATT_FUZZ_SECONDS (default 60) seconds (tools/fuzz.sh; its CSV goes to stderr here).
# 2 cores, ccache, ninja -j2. Set ATT_SKIP_SANITIZERS=1 to run only step 1.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
tools/setup.sh
jobs=${ATT_JOBS:-2}
# ccache keyed on paths relative to the clone, so a fresh clone in another folder
# reuses what an earlier build on this machine compiled
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true
export CTEST_OUTPUT_ON_FAILURE=1

echo "== ci preset ==" >&2
cmake --preset ci >/dev/null
cmake --build --preset ci -j"$jobs"
ctest --preset ci -j"$jobs" --timeout 600

if [[ "${ATT_SKIP_SANITIZERS:-0}" != 1 ]]; then
  echo "== asan preset ==" >&2
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j"$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    LSAN_OPTIONS=suppressions="$root/tools/lsan.supp" \
    ctest --preset asan -j"$jobs" -LE 'heavy|eval' --timeout 900

  echo "== tsan preset (threaded queue code) ==" >&2
  cmake --preset tsan >/dev/null
  mapfile -t tsan_tests < <(ctest --preset tsan -L tsan -N | sed -n 's/^ *Test *#[0-9]*: *//p')
  if ((${#tsan_tests[@]})); then
    cmake --build --preset tsan -j"$jobs" --target "${tsan_tests[@]}"
    TSAN_OPTIONS=halt_on_error=1 ctest --preset tsan -L tsan --timeout 600
  fi

  echo "== fuzz preset (libFuzzer, ${ATT_FUZZ_SECONDS:-60} s per harness) ==" >&2
  tools/fuzz.sh --seconds "${ATT_FUZZ_SECONDS:-60}" >&2
fi
echo "test-all: every test passed" >&2
