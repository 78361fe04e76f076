%YAML:1.0
---
# Logitech C270 at 640x480, from the thesis rig's ChArUco calibration (calib/README.md).
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 703.43, 0., 336.37, 0., 704.04, 236.83, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0.0214, 0.6879, -0.0037, 0.0029, -1.5255 ]
avg_reprojection_error: 0.157
board: "ChArUco 5x5 DICT_4X4_50 square 36 mm marker 30 mm"
date: "thesis rig (imported)"
