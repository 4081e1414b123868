#!/usr/bin/env bash
# The robustness benchmark: each condition of a world that is not its model alone, then all
# together, on the scenarios and seeds given, every mode through mbfuse_bench (results.md: ATE,
# max error, availability, NEES, confidently wrong frames, tracker false-valid frames).
#   benchmarks/robustness.sh OUT [SCENARIOS] [SEEDS] [MODES]
#   e.g. benchmarks/robustness.sh runs/robust "hallway door_sweep loop" "1 2 3"
set -euo pipefail
out=${1:?usage: robustness.sh OUT [SCENARIOS] [SEEDS] [MODES]}
scenarios=${2:-hallway door_sweep loop}
seeds=${3:-1 2 3}
modes=${4:-smoothing,reset,reset_gated,ekf,model}
bin=${BIN:-build/tools}
declare -A conditions=(
  [clean]=""
  [plain_walls]="--plain-walls 0.5"
  [clutter]="--clutter 8"
  [model_5cm]="--model-wall-offset 0.05"
  [all]="--plain-walls 0.5 --clutter 8 --model-wall-offset 0.05"
)
mkdir -p "$out"
for condition in clean plain_walls clutter model_5cm all; do
  sequences=()
  for scenario in $scenarios; do
    for seed in $seeds; do
      folder="$out/sequences/${scenario}_s${seed}_${condition}"
      [ -f "$folder/groundtruth.txt" ] ||
        "$bin/mbfuse_gen" --scenario "$scenario" --seed "$seed" ${conditions[$condition]} \
          --out "$folder" --quiet
      sequences+=("$folder")
    done
  done
  "$bin/mbfuse_bench" --sequences "${sequences[@]}" --modes "$modes" --out "$out/$condition"
done
echo "robustness.sh: results in $out/<condition>/results.md"
