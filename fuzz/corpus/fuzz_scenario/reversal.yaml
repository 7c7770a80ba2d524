# A direction reversal (the paper shows reversals tracked, with overshoot): 20 cm/s for 3 s,
# a 1 s ramp through zero to −20 cm/s (the train backs up, still facing +s), held.
# The grasp has to wait for tracking to be stable again after the reversal.
world:
  train:
    speed:
      knots:
        - {t_s: 0.0, v_mps: 0.2}
        - {t_s: 3.0, v_mps: 0.2}
        - {t_s: 4.0, v_mps: -0.2}
