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
# What the rendered point gets wrong in the same way lap after lap (the train's outline against
# the table, the sides each camera sees) the host takes out with a map it makes from its own
# model of the train (a box of the train's size drawn through the rig it calibrated), and half
# of each point's height error (the train's height is known) it takes off along the line of
# sight. The host knows only what DESIGN §10 allows: no oracle is on (docs/host.md).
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
  # The honest host's bias model: parameter set honest_host (scenarios/params/honest_host.yaml,
  # chosen on tuning seeds 1001-1010 by the command there); the oracles' runs side by side:
  # --params scenarios/params/render_oracles.yaml.
  bias_model: true             # after 2 m tracked, the bias map from the host's own train model
                               # (host::TrainModelScene; docs/host.md, "The honest bias model")
  bias_model_samples: 1        # the model's pixels sample their centres (hard edges, as the
                               # camera's point-sampled pixels)
  altitude_sight_share: 0.5    # half of each point's height error taken off along its line of
                               # sight (the other half is across it: docs/host.md)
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
