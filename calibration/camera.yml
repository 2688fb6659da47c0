%YAML:1.0
---
# The scene camera (marker-detector): 1280×720, ~70° horizontal field of view, mild barrel
# distortion. These are the intrinsics of the rendered recordings; replace them with
# `marker-detector calibrate` output for a real camera.
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 900., 0., 640., 0., 900., 360., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -0.12, 0.05, 5.0e-04, -3.0e-04, 0. ]
