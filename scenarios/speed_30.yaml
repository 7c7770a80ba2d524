# The paper's fastest train: 30 cm/s. Everything else is the default scenario's.
world:
  train:
    speed:
      knots:
        - {t_s: 0.0, v_mps: 0.3}
