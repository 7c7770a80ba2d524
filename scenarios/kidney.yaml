# A kidney: two end lobes (radius 0.125 m), a long gentle top and a right-hand dent
# (curvature −2.5 1/m) in the middle of the near side, joined by clothoids.
# Layout designed by scripts/track_layouts.py (kidney: length 1.343 m, 0.437..0.757 m from axis 1, closure miss 0.0000 mm).
# Everything else is the default scenario's.
world:
  track:
    kind: segments
    closed: true
    start_W: [0.701336, 0.021395, 0.01]
    start_heading_rad: 1.745329252
    segments:
      - {length_m: 0.080000000, curvature_1pm: -2.500000000}
      - {length_m: 0.050000000, curvature_1pm: -2.500000000, curvature_end_1pm: 8.000000000}
      - {length_m: 0.322032047, curvature_1pm: 8.000000000}
      - {length_m: 0.050000000, curvature_1pm: 8.000000000, curvature_end_1pm: 2.200000000}
      - {length_m: 0.169471034, curvature_1pm: 2.200000000}
      - {length_m: 0.169471034, curvature_1pm: 2.200000000}
      - {length_m: 0.050000000, curvature_1pm: 2.200000000, curvature_end_1pm: 8.000000000}
      - {length_m: 0.322032047, curvature_1pm: 8.000000000}
      - {length_m: 0.050000000, curvature_1pm: 8.000000000, curvature_end_1pm: -2.500000000}
      - {length_m: 0.080000000, curvature_1pm: -2.500000000}
