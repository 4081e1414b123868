#!/usr/bin/env bash
# The main job: install what is missing, build, render the synthetic hallway and door_sweep
# sequences (once; they are kept), and run the whole pipeline on them in every online mode with
# mbfuse_bench: model tracker alone, odometry, reset (the paper, ungated), reset_gated, ekf,
# smoothing (ours). Prints the table; results.md / results.json and per-run trajectories go to ${OUT_DIR:-out/main_job}/bench.
# MODES=reset,smoothing picks the modes; extra arguments go to mbfuse_bench (see its --help),
# e.g. --tracker-every 5.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_dependencies.sh
scripts/build.sh
out=${OUT_DIR:-out/main_job}
build=${BUILD_DIR:-build}
for scenario in hallway door_sweep; do
  if [ ! -f "$out/data/$scenario/groundtruth.txt" ]; then
    "$build"/tools/mbfuse_gen --scenario "$scenario" --out "$out/data/$scenario"
  fi
done
"$build"/tools/mbfuse_bench --sequences "$out/data/hallway" "$out/data/door_sweep" \
  --modes "${MODES:-model,odometry,reset,reset_gated,ekf,smoothing}" --out "$out/bench" "$@"
