#!/usr/bin/env bash
# The robustness benchmark: each condition of a world that is not its model alone (plain walls,
# clutter, a wall of the model 5 cm off, a door the model lacks, a wall the building lacks, four
# people crossing the view, TUM freiburg1's lens distortion, a D435-class sensor with exposure
# steps and a 5 ms depth-colour offset), the world's three together, then the world and the
# sensor together, on the scenarios and seeds given, every mode through mbfuse_bench
# (results.md: ATE, max error, availability, NEES, confidently wrong frames, tracker false-valid
# frames).
#   benchmarks/robustness.sh OUT [SCENARIOS] [SEEDS] [MODES]
#   e.g. benchmarks/robustness.sh runs/robust "hallway door_sweep loop" "1 2 3"
# CONDITIONS="sensor all" runs only those; sequences already rendered in OUT are reused.
set -euo pipefail
out=${1:?usage: robustness.sh OUT [SCENARIOS] [SEEDS] [MODES]}
scenarios=${2:-hallway door_sweep loop}
seeds=${3:-1 2 3}
modes=${4:-smoothing,reset,reset_gated,ekf,model}
bin=${BIN:-build/tools}
world="--plain-walls 0.5 --clutter 8 --model-wall-offset 0.05"
sensor="--sensor d435 --exposure-steps 0.2 --depth-time-offset 0.005"
declare -A conditions=(
  [clean]=""
  [plain_walls]="--plain-walls 0.5"
  [clutter]="--clutter 8"
  [model_5cm]="--model-wall-offset 0.05"
  [missing_door]="--model-missing-door door_3"
  [extra_wall]="--model-extra-wall"
  [people]="--people 4"
  [lens]="--lens-distortion 0.262383,-0.953104,-0.005358,0.002628,1.163314"
  [sensor]="$sensor"
  [world]="$world"
  [all]="$world $sensor"
)
only=${CONDITIONS:-clean plain_walls clutter model_5cm missing_door extra_wall people lens sensor world all}
mkdir -p "$out"
for condition in $only; do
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
