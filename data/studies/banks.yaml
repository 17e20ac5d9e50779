# The direction of travel learnt in banks: 12 flights on the nose (no ground velocity in the
# telemetry) over the four photographs of ground-photos/, each in a bank held for 5 s: the
# s-turn's +35 and -45 degrees and the turn's 40, skidding (turn_coordination 0), at 3 degrees of
# angle of attack the estimator is not told. Seeds 501-512 are this study's alone (601-612 give
# its second copy). Ours learns the airframe's angles in banks up to 36 degrees
# (altitude.direction_max_roll_deg); the variants learn in level flight only (20), and in any
# bank up to 60. About a minute with -j 2 on a 2-core machine.
name: banks
flights:
  - group: right35-lawn-meadow
    ground_velocity: 0
    scenario: s-turn
    start: 8
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/lawn-meadow.jpg
    texture_scale: 0.06
    seed: 501
  - group: left45-lawn-meadow
    ground_velocity: 0
    scenario: s-turn
    start: 21
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/lawn-meadow.jpg
    texture_scale: 0.06
    seed: 502
  - group: turn40-lawn-meadow
    ground_velocity: 0
    scenario: turn
    start: 4
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/lawn-meadow.jpg
    texture_scale: 0.06
    seed: 503
  - group: right35-road-parking-lawn
    ground_velocity: 0
    scenario: s-turn
    start: 8
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/road-parking-lawn.jpg
    texture_scale: 0.06
    seed: 504
  - group: left45-road-parking-lawn
    ground_velocity: 0
    scenario: s-turn
    start: 21
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/road-parking-lawn.jpg
    texture_scale: 0.06
    seed: 505
  - group: turn40-road-parking-lawn
    ground_velocity: 0
    scenario: turn
    start: 4
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/road-parking-lawn.jpg
    texture_scale: 0.06
    seed: 506
  - group: right35-farmland
    ground_velocity: 0
    scenario: s-turn
    start: 8
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/farmland.jpg
    texture_scale: 0.17
    seed: 507
  - group: left45-farmland
    ground_velocity: 0
    scenario: s-turn
    start: 21
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/farmland.jpg
    texture_scale: 0.17
    seed: 508
  - group: turn40-farmland
    ground_velocity: 0
    scenario: turn
    start: 4
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/farmland.jpg
    texture_scale: 0.17
    seed: 509
  - group: right35-dirt-road
    ground_velocity: 0
    scenario: s-turn
    start: 8
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/dirt-road.jpg
    texture_scale: 0.02
    seed: 510
  - group: left45-dirt-road
    ground_velocity: 0
    scenario: s-turn
    start: 21
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/dirt-road.jpg
    texture_scale: 0.02
    seed: 511
  - group: turn40-dirt-road
    ground_velocity: 0
    scenario: turn
    start: 4
    duration: 5
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/dirt-road.jpg
    texture_scale: 0.02
    seed: 512
variants:
  ours: {}
  level-only: {altitude: {direction_max_roll_deg: 20}}
  any-bank: {altitude: {direction_max_roll_deg: 60}}
