cam0:
  T_cam_imu:
  - [0.0, 1.0, 0.0, 0.01]
  - [-0.7071067811865475, 0.0, 0.7071067811865476, 0.02]
  - [0.7071067811865476, 0.0, 0.7071067811865475, -0.03]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: []
  camera_model: pinhole
  distortion_coeffs: [-0.01, 0.002, -0.0003, 0.00004]
  distortion_model: equidistant
  intrinsics: [110.9, 110.9, 79.5, 59.5]
  resolution: [160, 120]
  rostopic: /dvs/events
  timeshift_cam_imu: 0.0012
  tilt_deg: 45
