%YAML:1.0
width: 640
height: 480
fx: 20
fy: 20
cx: 320
cy: 240
distortion_model: equidistant
dist: [0, 0, 0, 0]
tilt_deg: 45
