#!/usr/bin/env bash
# Issue 22's acceptance grid for a grasp without a learned lap, in model mode: every shipped
# layout at 10 / 20 / 30 cm/s, the reversal scenario, and random tracks 1-20, for one
# configuration; then one table (success, median time from the first measurement to closure,
# closures within the first lap, median |closure cross|, safety violations) in OUT/table.md.
#   bash scripts/first_sight_eval.sh [OUT=first_sight] [SEEDS=100] [RANDOM_SEEDS=10] [sweep args]
# With no sweep args it evaluates the parameter set scenarios/params/first_sight.yaml on the
# acceptance seeds 1..SEEDS; e.g. `... --set control.grasp.min_track_m=0` with the first arg
# pair instead gives the default system without the set. Tuning uses --first-seed 1001.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-first_sight}
seeds=${2:-100}
random_seeds=${3:-10}
shift $(( $# > 3 ? 3 : $# ))
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(--params scenarios/params/first_sight.yaml)
tg=build/apps/trackgrasp/trackgrasp
mkdir -p "$out"

layouts=(default eased figure8 kidney random conveyor)
for layout in "${layouts[@]}"; do
  "$tg" sweep --scenario "scenarios/$layout.yaml" "${args[@]}" --vary speed=0.1,0.2,0.3 \
    --seeds "$seeds" --threads 2 --quiet --out "$out/$layout"
done
"$tg" sweep --scenario scenarios/reversal.yaml "${args[@]}" --seeds "$seeds" --threads 2 \
  --quiet --out "$out/reversal"
"$tg" sweep --scenario scenarios/random.yaml "${args[@]}" \
  --vary world.track.random.seed=$(seq -s, 1 20) --vary speed=0.1,0.2,0.3 \
  --seeds "$random_seeds" --threads 2 --quiet --out "$out/random_1_20"
python3 scripts/first_sight_table.py "$out" "${layouts[@]}" reversal random_1_20 \
  > "$out/table.md.tmp"
mv "$out/table.md.tmp" "$out/table.md"
cat "$out/table.md"
