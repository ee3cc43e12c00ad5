%YAML:1.0
---
# A default for a common 1280x720 webcam (about 70 degrees horizontal field of
# view, no distortion modelled). Good enough to start; run `arfluid calibrate`
# for your camera to get sub-millimetre tracking.
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 915., 0., 639.5, 0., 915., 359.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
