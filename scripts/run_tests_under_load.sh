#!/usr/bin/env bash
# The whole suite as scripts/run_tests.sh runs it, N times with busy processes beside it, then once
# more with the CPU count limited to one (taskset), as on a user's busy machine. Reports every
# failure and exits non-zero if any run failed (docs/testing.md, "Under load").
#   scripts/run_tests_under_load.sh [N]     N runs under load (default 3)
#   BUSY=2                                  busy processes beside each run
#   ONE_CPU=0                               leave out the one-CPU run
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
busy=${BUSY:-2}
build=${BUILD_DIR:-build}
scripts/install_dependencies.sh
scripts/build.sh
logs="$build/under_load"
mkdir -p "$logs"
busy_pids=()
stop_busy() { [ ${#busy_pids[@]} -eq 0 ] || kill "${busy_pids[@]}" 2>/dev/null || true; }
trap stop_busy EXIT
for _ in $(seq "$busy"); do
  yes >/dev/null &
  busy_pids+=($!)
done
failed=0
run_suite() {  # name, then the command's prefix (e.g. taskset -c 0)
  local name=$1
  shift
  local log="$logs/$name.log"
  local start=$SECONDS
  if "$@" ctest --test-dir "$build" --output-on-failure -j "${JOBS:-2}" >"$log" 2>&1; then
    echo "$name: passed ($(grep -E 'tests passed' "$log" | tail -1), $((SECONDS - start)) s)"
  else
    failed=$((failed + 1))
    echo "$name: FAILED after $((SECONDS - start)) s ($log):"
    grep -E '^\s*[0-9]+ - .*\((Failed|Timeout|SEGFAULT|Subprocess aborted|Exception)' "$log" | sed 's/^/  /' || true
  fi
}
echo "under load: $busy busy processes, $runs runs, then one on one CPU; logs in $logs"
for i in $(seq "$runs"); do run_suite "run_$i"; done
if [ "${ONE_CPU:-1}" != 0 ]; then run_suite one_cpu taskset -c 0; fi
if [ "$failed" -ne 0 ]; then
  echo "under load: $failed run(s) failed"
  exit 1
fi
echo "under load: every run passed"
