# A figure-eight with a level crossing: two lobes of radius 0.1 m, the straights cross at
# ±30° through the middle; the train turns left on one lobe and right on the other.
# Layout designed by scripts/track_layouts.py (figure8: length 1.531 m, 0.480..0.746 m from axis 1, closure miss 0.0000 mm).
# Everything else is the default scenario's.
world:
  track:
    kind: segments
    closed: true
    start_W: [0.580000, -0.000000, 0.01]
    start_heading_rad: 2.268928028
    segments:
      - {length_m: 0.173205081, curvature_1pm: 0.000000000}
      - {length_m: 0.418879020, curvature_1pm: -10.000000000}
      - {length_m: 0.346410162, curvature_1pm: 0.000000000}
      - {length_m: 0.418879020, curvature_1pm: 10.000000000}
      - {length_m: 0.173205081, curvature_1pm: 0.000000000}
