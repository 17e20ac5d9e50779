flights:
  duration: 0.3
  telemetry_dropout_s: [0.1, 100]
  imu_dropout_s: 0.3
  time_offset_ms: -400
