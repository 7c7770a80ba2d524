# The paper's slowest train: 10 cm/s. Everything else is the default scenario's
# (scenarios/default.yaml: every absent key takes its default).
world:
  train:
    speed:
      knots:
        - {t_s: 0.0, v_mps: 0.1}
