# Parameter set "render_oracles": the render scenario as it ran before the host was held to
# DESIGN §10 (issue 23), for the side-by-side comparison with the honest host:
# `trackgrasp sim|sweep --scenario scenarios/render.yaml --params
# scenarios/params/render_oracles.yaml`. Two oracles on — the ego-motion mask rendered through
# the simulator's renderer and scene, and the bias map from a synthetic lap through them — and
# the honest set's own bias model and height correction off. Every oracle a run was handed is
# listed in its summary.json ("oracles"). Figures: docs/host.md ("The honest bias model") and
# docs/ladder.md (rung "oracles").
oracle:
  ego_render: true              # the arm's mask from the simulator's renderer
  bias_synthesis: true          # the bias map from a synthetic lap through the renderer
sim:
  bias_model: false             # (the host's own train model: off)
  bias_model_samples: 4         # the model's default coverage samples (unused while it is off)
  altitude_sight_share: 0       # no height error taken off along the line of sight
