# A stadium eased by clothoids (curvature linear in s into and out of each bend): the
# same straights as the default, bends of radius 0.13 m.
# Layout designed by scripts/track_layouts.py (eased: length 1.617 m, 0.438..0.775 m from axis 1, closure miss 0.0000 mm).
# Everything else is the default scenario's.
world:
  track:
    kind: segments
    closed: true
    start_W: [0.737212, -0.124593, 0.01]
    start_heading_rad: 1.745329252
    segments:
      - {length_m: 0.300000000, curvature_1pm: 0.000000000}
      - {length_m: 0.100000000, curvature_1pm: 0.000000000, curvature_end_1pm: 7.692307692}
      - {length_m: 0.308407045, curvature_1pm: 7.692307692}
      - {length_m: 0.100000000, curvature_1pm: 7.692307692, curvature_end_1pm: 0.000000000}
      - {length_m: 0.300000000, curvature_1pm: 0.000000000}
      - {length_m: 0.100000000, curvature_1pm: 0.000000000, curvature_end_1pm: 7.692307692}
      - {length_m: 0.308407045, curvature_1pm: 7.692307692}
      - {length_m: 0.100000000, curvature_1pm: 7.692307692, curvature_end_1pm: 0.000000000}
