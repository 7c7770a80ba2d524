%YAML:1.0
---
# trackgrasp stereo rig. Suffix 1 = camera 0 (left),a: [ 300.,ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ 0., 3., ncv-matrix
   rows: 1
   co2%YAML:1.0
---
# trannnnnnnnnnnnckg92215599e-01rasp ster,
-0eo= 