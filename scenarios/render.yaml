# The closed loop on rendered frames (sim.mode: render): the default scenario, with the arm
# kept out of the train's image until the host's tracking is stable (docs/render_vision.md,
# "Parked tracking"). Everything else is the default scenario's.
#
# Why: a moving arm near the train is motion energy in the train's search window, and the
# hovering gripper pulled the rendered point 40-50 mm toward itself; with the hover of the
# paper's schema the render mode grasped 0 of 9 runs. Here the arm waits, still, beside the
# table (a still arm makes no motion energy), the host learns the path from clean frames, and
# once the predictions are stable the arm approaches, hovers and intercepts while the host
# coasts on what it learned (it drops measurements while the moving tool is within 0.3 m).
# At the contact time the jaws close only once the measured wrist has caught up with the
# commanded heading (docs/grasp_schema.md, "Where and when to close"). Planning the contact
# onto a straight (`--set control.grasp.straight_curvature_1pm=3`) helps at 20 cm/s and is off:
# at 10 cm/s no straight is reachable within the 30 s run.
sim:
  mode: render
  altitude: track              # the rail top's height: the rendered point sits 1-3 cm low
  arm_coast_m: 0.3
  start_tool_W: [0.25, -0.45, 0.3]  # over the table's near corner, 0.3 m from the track
control:
  grasp:
    park_until_stable: true
    approach_s: 1.0            # 0.45 m from the park to the first hover
    close_jaw_tolerance_rad: 0.07  # close only once the wrist has caught up with the heading
                                   # (4°): at 30 cm/s q6 overshoots at the bend exits
    close_wait_s: 0.5              # ... waiting up to 0.5 s past the contact time (0.3: the
                                   # aborted intercepts' retries hit the train in the bend)
