# Vision dropouts: both cameras occluded for 0.5 s while tracking settles, camera 1 alone for
# 1 s, both again for 0.2 s. The host coasts on its filter's predictions through each gap.
sim:
  dropouts:
    - {start_s: 3.0, duration_s: 0.5, camera: both}
    - {start_s: 4.5, duration_s: 1.0, camera: 1}
    - {start_s: 6.0, duration_s: 0.2, camera: both}
