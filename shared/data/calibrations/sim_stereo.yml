%YAML:1.0
---
# The simulated catching rig's stereo calibration (robot_agent/vision/stereo_calibration.hpp
# describes the format; room frame of shared/data/maps/catching.map: x from the arm to the launcher, y left,
# z up, metres; camera frames OpenCV's: x right, y down, z forward).
#
# Thesis §4.0.1: a 60 cm baseline pair mounted behind the robot, 320x240 at 50 Hz. Here both
# cameras sit on a bar 1.6 m behind the arm's base (x = -1.6: behind the arm's table, which
# ends at x = -0.45, just in front of the back wall at x = -1.83), 1.75 m above the floor
# (0.7 m above the arm's shoulder, so the arm hides little of the flight), at y = +-0.30,
# looking down the room at the launcher, pitched 10 degrees down and toed in 0.5 degrees each
# (the right camera also rolled 0.2 degrees, as a real mount would be). A 4 mm lens on a 1/3"
# sensor read out at 320x240 (f ~ 265 px, 62 x 48 degrees) keeps the ball wholly inside both
# images for every throw from the launcher's mouth (4.65, 0, 1.15) into the arm's catching
# window (60 x 60 cm at x = 0.4 around y = 0, z = 1.2; 0.6-1.0 s flights, apex up to 2.5 m),
# from launch until it passes the arm (x = 0) or drops onto the arm's table: at least 10 px
# to spare (tests/unit/vision/sim_stereo_rig_test.cpp checks it). Closer cameras lose the
# ball's last, steep descent at the bottom of the image.
# Depth resolution, z^2 / (f b) per pixel of disparity: 0.25 m at the launcher (6.3 m),
# 0.025 m at the catching window (2 m): centroids must be good to a small fraction of a pixel.
# Mildly different lenses and distortion per camera, as calibrated cameras are.
image_width: 320
image_height: 240
left:
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 266.8, 0, 161.2, 0, 266.4, 118.7, 0, 0, 1 ]
   distortion_coefficients: !!opencv-matrix
      rows: 1
      cols: 5
      dt: d
      data: [ -0.062, 0.018, 0.0004, -0.0003, 0 ]
   room_T_camera: !!opencv-matrix
      rows: 4
      cols: 4
      dt: d
      data: [ -0.008726535498, -0.1736415657, 0.9847702546, -1.6, -0.9999619231, 0.001515346987, -0.008593959816, 0.3, 0, -0.984807753, -0.1736481777, 1.75, 0, 0, 0, 1 ]
right:
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 264.2, 0, 158.3, 0, 264.5, 121.4, 0, 0, 1 ]
   distortion_coefficients: !!opencv-matrix
      rows: 1
      cols: 5
      dt: d
      data: [ -0.058, 0.015, -0.0002, 0.0005, 0 ]
   room_T_camera: !!opencv-matrix
      rows: 4
      cols: 4
      dt: d
      data: [ 0.008120360156, -0.1736709691, 0.9847702546, -1.6, -0.9999611205, 0.001975180747, 0.008593959816, -0.3, -0.003437620577, -0.9848017532, -0.1736481777, 1.75, 0, 0, 0, 1 ]
# right_R_left and right_t_left [m]: x_right = R x_left + T (cv::stereoCalibrate's R, T).
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0.9998521824, 0.0004600752738, 0.01718725137, -0.0004595596617, 0.9999998938, -3.394924794e-05, -0.01718726517, 2.604566222e-05, 0.9998522877 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.5999766723, 0.001185108448, 0.005156375889 ]
