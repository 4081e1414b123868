#!/usr/bin/env bash
# Builds the fuzz preset (clang, libFuzzer, ASan + UBSan) and runs each harness in fuzz/harnesses/
# for RUNS executions (default 1,000,000) or SECONDS seconds (default 600), whichever ends first.
# Usage: scripts/fuzz.sh [harness...]   (default: all). Crashes land in build-fuzz/findings/NAME/;
# a finding is fixed, then its input committed to fuzz/regressions/NAME/, which ctest replays.
set -euo pipefail
cd "$(dirname "$0")/.."
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake --preset fuzz "${launcher[@]}" >/dev/null
cmake --build build-fuzz -j "${JOBS:-2}" --target fuzzers
runs=${RUNS:-1000000}
seconds=${SECONDS_PER_HARNESS:-600}
if [ $# -gt 0 ]; then harnesses=("$@"); else
  harnesses=(); for f in fuzz/harnesses/*.cc; do harnesses+=("$(basename "$f" .cc)"); done
fi
# Coin's one-time allocations are not ours to fix (fuzz/lsan.supp says which).
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
status=0
for name in "${harnesses[@]}"; do
  work=build-fuzz/corpus/$name        # Grows here; the committed seeds stay as they are.
  findings=build-fuzz/findings/$name
  mkdir -p "$work" "$findings"
  echo "== $name"
  if ! build-fuzz/fuzz/fuzz_"$name" -runs="$runs" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 \
      -artifact_prefix="$findings/" "$work" "fuzz/corpus/$name" >"build-fuzz/$name.log" 2>&1; then
    status=1
    echo "   FOUND: see build-fuzz/$name.log and $findings/"
  fi
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb" \
    "build-fuzz/$name.log" | sed 's/^/   /' || true
done
exit $status
