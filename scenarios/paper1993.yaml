# The 1993 system, as close as the project can build it (Allen et al., IEEE T-RA 9(2), 1993),
# in the render mode: rendered frames through DESIGN §4's pipe1993 PIPE program at its defaults
# (3x3 smoothing, |I0 − I1|, K = 16, T = 10 — not the render mode's tuned program), the paper's
# filter (no path learning), the arm hovering over the predicted train while it tracks (the
# paper's schema: no parking), INTERCEPT as soon as tracking is stable (no tracked distance
# first), the open-loop intercept, the 1993 half turn of the wrist at a joint limit (no q6 room
# gate), no ego-motion mask and no bias map, the rig the host calibrated itself (oracle.true_rig
# auto). What stays ours because the project's safety and contact models need it: the approach
# drive to the first hover (approach_s 0.5 s: a step command sweeps the open fingers across the
# train), the settle tests, the 15-cycle latency and the 100 ms look-ahead (the paper's).
# docs/ladder.md climbs from here to scenarios/render.yaml one change at a time.
sim:
  mode: render
  filter: paper
  duration_s: 30
vision:
  pipe: {profile: pipe1993, smooth: 3x3, border: replicate, temporal: I0-I1,
         gradient_shift: 2, lut_gain: 16, threshold: 10, it_floor: 1}
control:
  grasp:
    closed_loop_intercept: false
    min_track_m: 0
    q6_room_gate: false
oracle:
  ego_render: false            # no ego-motion mask (an oracle; the default too)
