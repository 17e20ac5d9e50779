%YAML:1.0
gyro_bias: [1e308, 0, 0]
altitude_filter:
  gain_per_s: 1e300
slicerr:
  window_ms: 20
