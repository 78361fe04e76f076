%YAML:1.0
---
# The digital twin's camera: 1280x720, half a metre above the plate, mild barrel distortion.
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1100., 0., 639.5, 0., 1100., 359.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.05, 0.02, 0., 0., 0. ]
avg_reprojection_error: 0.
board: "ChArUco 5x5 DICT_4X4_50 square 36 mm marker 30 mm"
date: "digital twin"
