# A random closed track (world.track.kind: random): a smooth convex loop of 1.6 m around the
# default centre, its curvature within 8 1/m, drawn from the seed (`--set
# world.track.random.seed=N` for another; the same seed, the same track).
world:
  track:
    kind: random
    random: {seed: 1, length_m: 1.6, max_curvature_1pm: 8}
