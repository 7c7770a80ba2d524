#!/usr/bin/env bash
# A trackgrasp sweep as a Slurm job array and a merge job that runs when every task succeeded.
#
#     bash scripts/slurm_sweep.sh OUT TASKS TIME THREADS -- SWEEP_ARGS...
#     bash scripts/slurm_sweep.sh sw 8 01:00:00 4 -- --vary speed=0.1,0.2,0.3 --seeds 100
#
# OUT: the merged sweep's folder (the shards go to OUT.shards/NNN); TASKS: array tasks
# (shards); TIME: each task's --time (a task killed at its limit by SIGTERM keeps its finished
# runs: resubmit with `trackgrasp sweep --resume OUT.shards/NNN`); THREADS: each task's
# --cpus-per-task and --threads. SWEEP_ARGS: trackgrasp sweep's plan options (not --out,
# --shard, --threads). TRACKGRASP (default: the build's CLI) names the binary, SBATCH the
# submit command; DRY_RUN=1 prints the two sbatch command lines instead of submitting.
# Prints the array's and the merge's job ids.
set -euo pipefail
if [ $# -lt 5 ] || [ "$5" != "--" ]; then
  echo "usage: $0 OUT TASKS TIME THREADS -- SWEEP_ARGS..." >&2
  exit 2
fi
out=$1 tasks=$2 time=$3 threads=$4
shift 5
case $tasks in '' | *[!0-9]* | 0) echo "$0: TASKS: a positive integer, got '$tasks'" >&2; exit 2 ;; esac
case $threads in '' | *[!0-9]* | 0) echo "$0: THREADS: a positive integer, got '$threads'" >&2; exit 2 ;; esac
cli=${TRACKGRASP:-$(cd "$(dirname "$0")/.." && pwd)/build/apps/trackgrasp/trackgrasp}
sbatch=${SBATCH:-sbatch}
shards=$out.shards
mkdir -p "$shards"
quoted=$(printf ' %q' "$@")
array_cmd=("$sbatch" --parsable --job-name=trackgrasp-sweep --array="0-$((tasks - 1))"
  --time="$time" --cpus-per-task="$threads" --output="$shards/slurm-%A_%a.out"
  --wrap="exec $(printf %q "$cli") sweep$quoted --shard auto --threads $threads --quiet --out $(printf %q "$shards")/\$(printf %03d \$SLURM_ARRAY_TASK_ID)")
dirs=$(for ((i = 0; i < tasks; i++)); do printf ' %q' "$shards/$(printf %03d "$i")"; done)
merge_wrap="exec $(printf %q "$cli") sweep-merge --out $(printf %q "$out")$dirs"
if [ "${DRY_RUN:-0}" = 1 ]; then
  printf '%q ' "${array_cmd[@]}"
  echo
  printf '%q ' "$sbatch" --parsable --job-name=trackgrasp-merge --dependency=afterok:ARRAY_JOB_ID \
    --output="$shards/slurm-merge-%j.out" --wrap="$merge_wrap"
  echo
  exit 0
fi
array_id=$("${array_cmd[@]}")
array_id=${array_id%%;*}
merge_id=$("$sbatch" --parsable --job-name=trackgrasp-merge --dependency="afterok:$array_id" \
  --output="$shards/slurm-merge-%j.out" --wrap="$merge_wrap")
echo "array job $array_id ($tasks tasks), merge job ${merge_id%%;*} (after the array succeeds)"
