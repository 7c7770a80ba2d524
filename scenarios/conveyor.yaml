# An open path (a conveyor that never comes back): a straight, an arc of radius 0.75 m about
# the arm's axis 1 over 100°, a straight — 1.71 m, the longest straight–curve–straight
# that stays over the table and 0.42–0.78 m from axis 1 (docs/sim.md, "Paths"). The train
# stops at the end and the run ends there (summary.json: train_at_end).
world:
  track:
    kind: segments
    closed: false
    start_W: [0.328882, -0.703091, 0.01]
    start_heading_rad: 0.698131701
    segments:
      - {length_m: 0.2}
      - {length_m: 1.308996939, curvature_1pm: 1.333333333}
      - {length_m: 0.2}
sim:
  duration_s: 12
