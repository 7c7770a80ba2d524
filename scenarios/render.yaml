# The closed loop on rendered frames (sim.mode: render): the default scenario, with the arm
# kept out of the train's image until the host's tracking is stable (docs/render_vision.md,
# "Parked tracking"). Everything else is the default scenario's.
#
# Why: a moving arm near the train is motion energy in the train's search window, and a
# gripper hovering over the train pulls the rendered point toward itself (docs/journal/
# 2026-12-24-render-vision.md). Here the arm waits, still, beside the
# table (a still arm makes no motion energy), the host learns the path from clean frames, and
# once the predictions are stable the arm approaches, hovers and intercepts while the host
# coasts on what it learned (it drops measurements while the moving tool is within 0.3 m).
# What the rendered point gets wrong in the same way lap after lap (the train's shadow, the
# table it uncovers) the host takes out with a map it makes from a synthetic lap.
# At the contact time the jaws close only once the measured wrist has caught up with the
# commanded heading (docs/grasp_schema.md, "Where and when to close"). The contact is planned
# onto a straight of the lap the schema recorded, half a second into it, after the host has
# seen 2.6 laps (4 m): where the host coasts best and the heading the jaws must match holds
# still. 55 s, so that at 10 cm/s (4 m = 40 s) a straight is still reachable.
sim:
  mode: render
  duration_s: 55
  altitude: track              # the rail top's height: the rendered point sits 1-3 cm low
  arm_coast_m: 0.3
  start_tool_W: [0.25, -0.45, 0.3]  # over the table's near corner, 0.3 m from the track
control:
  grasp:
    park_until_stable: true
    approach_s: 1.0            # 0.45 m from the park to the first hover
    min_track_m: 4.0           # 2.6 laps: the host's 2 s coasts 5-8 mm off at 30 cm/s (1.6 laps:
                               # 15-20 mm; docs/render_vision.md)
    straight_curvature_1pm: 3  # the contact on a straight of the recorded lap ...
    straight_entry_s: 0.5      # ... at least 0.5 s into it (the wrist settles after the bend)
    close_jaw_tolerance_rad: 0.07  # close only once the wrist has caught up with the heading
                                   # (4°): at 30 cm/s q6 overshoots at the bend exits
    close_wait_s: 0.5              # ... waiting up to 0.5 s past the contact time (0.3: the
                                   # aborted intercepts' retries hit the train in the bend)
oracle:
  bias_synthesis: true         # after 2 m tracked, a synthetic lap through the simulator's
                               # renderer maps the rendered point's error per place (10-20 mm,
                               # the same lap after lap) and the host subtracts it (docs/
                               # render_vision.md, "Bias calibration"); an oracle (docs/host.md)
