#!/usr/bin/env bash
# Builds the asan-ubsan preset (ASan + UBSan, any undefined behaviour fatal) and runs the unit
# tests under it, the fuzz replays included (docs/testing.md). Not part of .ci/run: the
# instrumented build takes longer than the rest of CI (benchmarks/README.md has the times).
set -euo pipefail
cd "$(dirname "$0")/.."
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake --preset asan-ubsan "${launcher[@]}" >/dev/null
cmake --build build-asan -j "${JOBS:-2}"
# The SDKs' own never-freed allocations (fuzz/lsan.supp says which and why).
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
# Left out, and said so: under ASan, OpenNI2 2.2's Dummy driver thread reads through a near-null
# pointer inside libOpenNI2 while a refused recording is closed (not in a normal build, and not in
# our code); the process then never exits.
excluded='OpenNI2SourceTest.UnplayableRecordingIsRefusedInsteadOfBlocking'
echo "sanitized tests: leaving out $excluded (see this script)"
ctest --test-dir build-asan -L unit -E "$excluded" --output-on-failure -j "${JOBS:-2}"
