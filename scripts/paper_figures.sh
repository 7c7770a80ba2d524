#!/usr/bin/env bash
# Generated equivalents of the paper's Figs. 4, 5 and 19 (docs/paper_figures.md):
#
#     bash scripts/paper_figures.sh [OUT]      # OUT default: docs/img
#
# Fig. 4 (the two camera images) and Fig. 19 (the intercept, the grasp and the lift): both
# camera views of one render-mode run of scenarios/render.yaml (seed 1, 20 cm/s) at the first
# vision cycle of TRACK, INTERCEPT, GRASP and LIFT (`trackgrasp sim --snapshots`); Fig. 5 (the
# motion energy): the PIPE's stage dump of one measurement of that run while it tracks
# (`--dump`, the contact sheet of every stage of both cameras; the thresholded motion energy is
# stage 8). The same run's plots are the README's render plots (render_setpoints_xyz.png,
# render_track_xy.png); the default scenario's run gives Figs. 13–17 (sim_arc_length.png,
# sim_setpoints_xyz.png, sim_track_xy.png) and the full filter-eval grid its XY, arc-length and
# Rice plots (filter_eval_*.png). TRACKGRASP names the binary (default: the build's CLI). Every
# file is written to a temporary name and renamed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/img}
cli=${TRACKGRASP:-$root/build/apps/trackgrasp/trackgrasp}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
# Cycle 300 (5 s): the arm is still parked, the host tracks the train with the search window.
(cd "$root" && "$cli" sim --scenario scenarios/render.yaml --snapshots \
  --dump "$work/dump" --dump-cycles 300:300 --out "$work/run" > "$work/run.log")
put() {  # put SRC NAME: copy into OUT atomically
  cp "$1" "$out/.$2.tmp" && sync "$out/.$2.tmp" && mv "$out/.$2.tmp" "$out/$2"
}
snap() { ls "$work/run"/snapshot_*_"$1".png | head -1; }
put "$(snap TRACK)" paper_fig04_cameras.png
put "$work/dump/cycle_000300/contact_sheet.png" paper_fig05_motion_energy.png
put "$(snap INTERCEPT)" paper_fig19_intercept.png
put "$(snap GRASP)" paper_fig19_grasp.png
put "$(snap LIFT)" paper_fig19_lift.png
put "$work/run/setpoints_xyz.png" render_setpoints_xyz.png
put "$work/run/track_xy.png" render_track_xy.png
(cd "$root" && "$cli" sim --out "$work/default" > "$work/default.log")
put "$work/default/arc_length.png" sim_arc_length.png
put "$work/default/setpoints_xyz.png" sim_setpoints_xyz.png
put "$work/default/track_xy.png" sim_track_xy.png
(cd "$root" && "$cli" filter-eval --out "$work/eval" > "$work/eval.log")
put "$work/eval/xy_trajectory.png" filter_eval_xy.png
put "$work/eval/arc_length.png" filter_eval_arc_length.png
put "$work/eval/rice_histogram.png" filter_eval_rice.png
grep -E "^(SUCCESS|FAILURE)" "$work/run.log" || true
echo "wrote $out/paper_fig04_cameras.png, paper_fig05_motion_energy.png, paper_fig19_{intercept,grasp,lift}.png,"
echo "  render_{setpoints_xyz,track_xy}.png, sim_{arc_length,setpoints_xyz,track_xy}.png, filter_eval_{xy,arc_length,rice}.png"
