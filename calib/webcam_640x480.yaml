%YAML:1.0
---
# A default for a common 640x480 webcam (about 60 degrees horizontal field of
# view, no distortion modelled). Good enough to start; run `arfluid calibrate`
# for your camera to get sub-millimetre tracking.
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 555., 0., 319.5, 0., 555., 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
