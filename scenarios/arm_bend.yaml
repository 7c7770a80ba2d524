# `trackgrasp arm --scenario scenarios/arm_bend.yaml`: the train starts at the first bend, so
# that tracking, the open-loop intercept and the grasp all fall on the half circle, where the
# schema's constant-curvature extrapolation is exact. (In the default scenario the intercept
# spans the straight-to-bend junction: the open-loop move misses by 7 mm and 18°.)
world:
  train:
    s0_m: 0.30
# With perfect vision there is no path for `best` to learn: intercept as soon as tracking is
# stable (the default waits 2.5 m, which would carry the train past the bend).
control:
  grasp:
    min_track_m: 0
