%YAML:1.0
---
# The synthetic camera with a webcam-like lens (barrel distortion k1 = -0.25,
# k2 = 0.08): `--calib` this with a synthetic source to film through it.
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 900., 0., 639.5, 0., 900., 359.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.25, 0.08, 0., 0., 0. ]
