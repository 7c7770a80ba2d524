#!/usr/bin/env bash
# The fault-injection sweep (issue 7): the default scenario (model vision, best filter) under
# each fault at a few levels, SEEDS seeds each, with `trackgrasp sweep`; then one table —
# fault, level, runs, success rate, safety violations — in OUT/fault_table.md.
#   bash scripts/fault_sweep.sh [OUT=fault_sweep] [SEEDS=20] [extra sweep args, e.g. --set mode=render]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-fault_sweep}
seeds=${2:-20}
shift $(( $# > 2 ? 2 : $# ))
tg=build/apps/trackgrasp/trackgrasp
mkdir -p "$out"

# name | key | levels (';'-separated when a level holds commas)
faults=(
  "none|sim.seed|1"
  "vision dropout, both cameras (s)|sim.dropouts|[{start_s: 4, duration_s: 0.1}];[{start_s: 4, duration_s: 0.5}];[{start_s: 4, duration_s: 1.0}]"
  "vision dropout, camera 0 (s)|sim.dropouts|[{start_s: 4, duration_s: 0.5, camera: 0}];[{start_s: 4, duration_s: 1.0, camera: 0}]"
  "spurious motion from 0 s (weight)|sim.faults.distractor|{weight: 0.1, start_s: 0, duration_s: 60};{weight: 0.3, start_s: 0, duration_s: 60}"
  "spurious motion from 2 s, on the track (weight)|sim.faults.distractor|{weight: 0.1, start_s: 2, duration_s: 60, centre_W: [0.43, 0.0, 0.02], radius_m: 0.05};{weight: 0.3, start_s: 2, duration_s: 60, centre_W: [0.43, 0.0, 0.02], radius_m: 0.05}"
  "centroid outliers (per centroid)|sim.faults.outlier_probability|0.02,0.1,0.3"
  "dropped frames (per cycle)|sim.faults.frame_drop_probability|0.1,0.3,0.5"
  "packet loss|control.link.drop_probability|0.1,0.3,0.5"
  "packet corruption|control.link.corrupt_probability|0.1,0.3,0.5"
  "delay burst 3-5 s (extra s)|sim.faults.link_bursts|[{start_s: 3, duration_s: 2, extra_latency_s: 0.05}];[{start_s: 3, duration_s: 2, extra_latency_s: 0.2}]"
  "loss burst 3-5 s (probability)|sim.faults.link_bursts|[{start_s: 3, duration_s: 2, drop_probability: 0.5, corrupt_probability: 0.5}]"
  "stalled trajectory-generator input (s)|sim.faults.stalls|[{start_s: 4, duration_s: 0.2}];[{start_s: 4, duration_s: 0.5}];[{start_s: 4, duration_s: 1.0}]"
  # The default run intercepts at 13.3 s (seed 1; 13-14 s over seeds 1-20): these hit the
  # intercept itself, or the last seconds of TRACK before it.
  "vision dropout at 13.4 s, both cameras (s)|sim.dropouts|[{start_s: 13.4, duration_s: 0.5}];[{start_s: 13.4, duration_s: 1.0}]"
  "stalled input at 13.4 s (s)|sim.faults.stalls|[{start_s: 13.4, duration_s: 0.5}];[{start_s: 13.4, duration_s: 1.0}]"
)

table="$out/fault_table.md"
{
  echo "| fault | level | runs | success | rate | safety violations |"
  echo "|---|---|---|---|---|---|"
} > "$table.tmp"
i=0
for f in "${faults[@]}"; do
  IFS='|' read -r name key levels <<< "$f"
  dir="$out/f$i"
  if [ "$name" = "none" ]; then
    "$tg" sweep --quiet --seeds "$seeds" --out "$dir" "$@" > /dev/null
  else
    "$tg" sweep --quiet --vary "$key=$levels" --seeds "$seeds" --out "$dir" "$@" > /dev/null
  fi
  # results.csv: run, <axis>, seed, success, ..., safety_violations, sim_s, error
  awk -F, -v name="$name" -v axis=$([ "$name" = "none" ] && echo 0 || echo 1) '
    NR == 1 { for (c = 1; c <= NF; ++c) { if ($c == "success") s = c; if ($c == "safety_violations") v = c }; next }
    { level = axis ? $2 : "-"; if (!(level in n)) order[++k] = level; n[level]++; ok[level] += $s; viol[level] += $v }
    END { for (j = 1; j <= k; ++j) { l = order[j];
            printf "| %s | %s | %d | %d | %.0f%% | %d |\n", name, l, n[l], ok[l], 100 * ok[l] / n[l], viol[l] } }
  ' "$dir/results.csv" >> "$table.tmp"
  i=$((i + 1))
done
mv "$table.tmp" "$table"
cat "$table"
