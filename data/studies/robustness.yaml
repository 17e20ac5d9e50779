# The output's robustness suite: 33 short flights of what a user meets, none of them tuned on
# (the filter was tuned on other seeds, its output sigma on other flights). Different seeds and
# ground textures, a real photograph among them (a DAVIS346's APS frame of a lab, 17 x 13 m on
# the ground, mirrored), three cameras
# (320x240 tilted 30, 45 and 60 degrees; a DAVIS346's 346x260; 640x480 with barrel
# distortion), buildings beside the path, flights that start badly
# (in a 30 degree bank, at 3 m, mid-descent, with a first window of very few events), and the
# faults of real logs (gyro bias, telemetry dropouts, an airspeed 3 m/s off as a wind along
# the nose makes it), a crosswind, a headwind and high angles of attack. Each flight is run
# by ours (the robust filter, the velocity from the ground velocity when the telemetry has it),
# with the thesis' velocity (the airspeed along the nose), with the direction of travel from
# the flow and the ground speed, and with the Kalman and low-pass output filters. The summary's last
# table is the suite's verdict: the median and worst flight, the flights a filter made worse
# than its raw input, the lowest coverage, and how often the error was within 2 sigma.
# About 6 minutes with -j 2 on an idle 2-core machine.
name: robustness
flights:
  - {group: cruise, scenario: cruise, duration: 8, resolution: 320x240, seed: [1, 2, 3]}
  - {group: mission, scenario: mission, duration: 10, resolution: 320x240, seed: [4, 5]}
  - {group: camera-tilt, scenario: mission, duration: 8, resolution: 320x240, seed: 6, tilt_deg: [30, 60]}
  - {group: buildings, scenario: mission, duration: 8, resolution: 320x240, seed: 23, buildings: 6}
  - {group: davis346, scenario: mission, duration: 8, resolution: 346x260, seed: [7, 8]}
  - group: vga-distorted
    scenario: mission
    start: 11
    duration: 3
    resolution: 640x480
    distortion_k1: -0.15
    seed: [9, 10]
  - {group: bank-start, scenario: mission, start: 49, duration: 6, resolution: 320x240, seed: [11, 12]}
  - {group: start-at-3m, scenario: landing, start: 18, duration: 3, resolution: 320x240, seed: [13, 14]}
  - {group: mid-descent, scenario: mission, start: 11, duration: 8, resolution: 320x240, seed: [15, 16]}
  - group: sparse-start
    scenario: mission
    duration: 6
    resolution: 320x240
    sensitivity: very-low
    lux: 50
    seed: [17, 18]
  - {group: gyro-bias, scenario: mission, duration: 8, resolution: 320x240, gyro_bias_deg_s: 0.5, seed: [19, 20]}
  - group: telemetry-dropout
    scenario: mission
    duration: 10
    resolution: 320x240
    telemetry_dropout_s: [0.5, 1, 2]
    seed: 21
  - {group: airspeed-error, scenario: mission, duration: 8, resolution: 320x240, airspeed_error_m_s: [3, -3], seed: 22}
  - {group: crosswind, scenario: mission, duration: 8, resolution: 320x240, wind_e: 4, seed: [24, 25]}
  - {group: high-aoa, scenario: mission, duration: 8, resolution: 320x240, aoa_deg: 6, seed: 26}
  - {group: headwind-aoa, scenario: cruise, duration: 8, resolution: 320x240, wind_n: -4, aoa_deg: 5, seed: 27}
  - group: real-photo
    scenario: mission
    duration: 8
    resolution: 320x240
    texture: ../davis346-aestream/aps_frame.png
    texture_scale: 0.05
    seed: [28, 29]
variants:
  ours: {}
  thesis-velocity:
    altitude: {velocity_source: nose}
  flow-direction:
    altitude: {velocity_source: flow-direction}
  kalman:
    altitude_filter: {mode: kalman}
  low-pass:
    altitude_filter: {mode: low-pass}
