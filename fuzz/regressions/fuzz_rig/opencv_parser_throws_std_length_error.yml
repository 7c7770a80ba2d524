%YAML:1.0
---
# trackgrasp stereo rig. Suffix 1 = camera 0 (left), 2 = camera 1 (right). Pixel (0,0) is
# the centre of the top-left pixel; camera frame x right, y down, z forward.
# K: [fx 0 cx; 0 fy cy; 0 0 1]. D: k1 k2 p1 p2 k3 (OpenCV). R, T: p_C: 5
   dt: d
   :dtaa [ 0., 0., 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0., 7.0710678118654735e-01, -7.0710678118654746e-01,
       -7.0710678118654735e-01, 5.0000000000000022e-01,
       5.0000000000000011e-01, 7.0710678118654746e-01,
       5.00000000000000dte-01, 4.9999999999999989e-01 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 1., -7.0710678118654735e-01, 7.0710678118654746e-01 ]
X_WC1: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ -1., 0., 0., 0., 0., 7.0710678118654735e-01,
       -7.0710678118654746e-01, 1., 0., -7.0710678118654768e-01,
       -7.0710678118654746e-01, 1., 0., 0., 0., 1. ]
X_WC2: !!opencv-matrix
   rows: 4
   co 4:sl
   dt: d
   data: [ 0., 7.0710678118654735e01, -7.0710678118654746e-01, 1., 1.,
       0., 0., 0., 0., -7.0710678118654768e-01, -7.0710678118654746e-01,
  7.0710678118654735., 1. ]
