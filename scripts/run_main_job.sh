#!/usr/bin/env bash
# The main job: install what is missing, build, and compare every fusion mode (reset vs smoothing
# and the rest) on simulated hallway and door_sweep measurements. Extra arguments go to
# mbfuse_sim_bench (see its --help).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_dependencies.sh
scripts/build.sh
out=${OUT_DIR:-out/sim_bench}
mkdir -p "$out"
"${BUILD_DIR:-build}"/benchmarks/mbfuse_sim_bench --scenario hallway,door_sweep \
  --modes odometry,reset,ekf,smoothing,batch --seeds 10 --json "$out/results.json" --out "$out" "$@"
echo "results: $out/results.json, TUM trajectories of the first seed in $out/"
