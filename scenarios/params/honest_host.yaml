# Parameter set "honest_host": the render mode's host with no oracle (issue 23; DESIGN §10).
# scenarios/render.yaml carries these values itself (its runs are this set's), so over it
# `--params scenarios/params/honest_host.yaml` changes nothing; over another render-mode
# scenario it gives that one the honest bias model. The oracles off; the bias calibration
# through the host's own train model (host::TrainModelScene) with point-sampled pixels; half of
# each measurement's height error (against the train's known centre height) taken off along
# its line of sight.
# Chosen on the tuning seeds 1001-1010 (never the acceptance seeds 1-100) by
#   trackgrasp sweep --scenario scenarios/render.yaml \
#       --params scenarios/params/render_oracles.yaml --set oracle.ego_render=false \
#       --set oracle.bias_synthesis=false --set sim.bias_model=M --set sim.bias_model_samples=N \
#       --set sim.altitude_sight_share=S --vary speed=0.1,0.2,0.3 --seeds 10 --first-seed 1001
# for the (M, N, S) of docs/journal/2026-12-24-honest-host.md, "Session 19" (the 0.5 share: one
# tuning run's errors against the truth, seed 1001: half the height error along the line of
# sight, half across it). Results, the alternatives tried and the acceptance
# figures: docs/host.md ("The honest bias model") and docs/journal/2026-12-24-honest-host.md.
oracle:
  ego_render: false             # the arm's mask from the renderer: off
  bias_synthesis: false         # the bias lap through the simulator's renderer: off
sim:
  bias_model: true              # the bias lap through the host's own train model instead
  bias_model_samples: 1         # the model's pixels sample their centres (hard edges)
  altitude: track               # the filter's height: the train's, known
  altitude_sight_share: 0.5     # half the height error taken off along the line of sight
