#!/usr/bin/env bash
# clang-tidy with the project's .clang-tidy over every project source in a configured build's
# compile_commands.json (default build/, configured by scripts/build.sh). Exit 1 on any finding.
# The tidy preset does the same while compiling: cmake --preset tidy && cmake --build build-tidy
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
# g++ 12 compiles C++17 by default, so CMake passes no -std flag; clang 14's default is C++14.
run-clang-tidy -quiet -p "$build_dir" -j "${JOBS:-2}" -extra-arg=-std=c++17 \
  "^$PWD/(factors|estimator|common|evaluation|frontends|tools|benchmarks|fuzz|tests|examples|ros)/.*\.cc$" \
  >"$build_dir/tidy.log" 2>&1 || true
if grep -E "(warning|error): " "$build_dir/tidy.log" | grep -v "^Suppressed"; then
  echo "tidy: findings above (full output: $build_dir/tidy.log)"
  exit 1
fi
echo "tidy: clean ($(grep -c '^clang-tidy' "$build_dir/tidy.log" || true) files)"
