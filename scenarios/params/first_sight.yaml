# Parameter set "first_sight": a grasp that does not wait for a learned lap (issue 22), for any
# scenario: `trackgrasp sim|sweep --scenario S --params scenarios/params/first_sight.yaml`.
# Chosen on the tuning seeds 1001-1050 (model mode; never the acceptance seeds 1-100) by
#   trackgrasp sweep --scenario scenarios/L.yaml --params scenarios/params/first_sight.yaml \
#       --vary speed=0.1,0.2,0.3 --seeds 50 --first-seed 1001
# for L in default, eased, figure8, kidney, random, conveyor (and reversal without --vary),
# against the default system with min_track_m 0; the straight plan (straight_*) on seeds
# 1001-1010 by
#   bash scripts/first_sight_eval.sh OUT 10 3 --params scenarios/params/first_sight.yaml \
#       --first-seed 1001 --set control.grasp.straight_entry_s=E   (E = 0, 0.2, 0.5)
# with and without the plan. Results, the alternatives tried and the
# acceptance figures: docs/grasp_schema.md ("First sight") and
# docs/journal/2026-12-24-first-sight.md.
control:
  grasp:
    min_track_m: 0                # the intercept may start on the first lap
    consistency_lag_s: 0.1        # stable / close only while the predictions agree over 0.1 s
    close_jaw_tolerance_rad: 0.05 # close only with the measured jaws within 2.9 deg of the command
    close_wait_s: 0.5             # ... else abort 0.5 s after the contact time and try again
    straight_curvature_1pm: 3     # once a lap is recorded (never before): the contact on a
    straight_entry_s: 0.2         #   straight (|curvature| <= 3 1/m), >= 0.2 s into it
sim:
  filter_params:
    inner_local: 1                # best's first-lap predictor: `local`, not ctrv
    local_window_m: 0.25          # local's windows: 0.125 / 0.25 / 0.5 m of path,
    local_min_window_s: 1.0       #   at least 0.5 / 1 / 2 s (a slow train's heading needs time)
    local_curvature_rate_sigma: 1 # kappa1's prior (1/m^2): nearly arcs, a steadier heading
