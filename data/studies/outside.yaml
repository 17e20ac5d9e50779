# The outside suite: 28 short flights unlike our default ones, for the accuracy work, none of
# them tuned on. Real aerial photographs as the ground (ground-photos/, see its README for the
# credits), sustained banks of both signs (the s-turn's +35 and -45 degrees), coordinated and
# skidding (turn_coordination 0: the body keeps its pitch in the bank, so the air meets it from
# the side by about the angle of attack times the bank's sine), airframes at 1-5 degrees of
# angle of attack and 0-2 of sideslip, landings down to 2 m, flights of 1-2 s, and three cameras
# (320x240, a DAVIS346's 346x260, 640x480 with barrel distortion). The estimator is told none
# of the airframe's angles: aoa_deg and sideslip_deg move only the simulated aircraft, and the
# pipeline keeps its own altitude.angle_of_attack_deg. Half the groups fly with telemetry
# that has no ground velocity (`ground_velocity: 0`: the airspeed and the attitude only, as a
# fixed-wing log without the GPS's velocity), so that the velocity's direction must come from
# the flow or the nose. Seeds 201-217 are this suite's alone.
# The photographs' scales (their ground size is not recorded): road-parking-lawn.jpg and
# lawn-meadow.jpg 0.06 m per pixel (the two-lane road is about 120 px, 7 m, wide; 138 x 104 m);
# farmland.jpg 0.17 m (its paved lane about 24 px, 4 m; field strips 50-80 m across; 392 x
# 294 m); dirt-road.jpg 0.02 m (the dirt road about 300 px, 6 m; 40 x 30 m).
# Each flight is run by ours (the robust filter, the velocity from the ground velocity when the
# telemetry has it), with the thesis' velocity (the airspeed along the nose), with the
# direction of travel from the flow and the ground speed, and with the Kalman and low-pass
# output filters.
# About 5 minutes with -j 2 on an idle 2-core machine (estimated from three of its flights timed
# on a busy one; not yet run whole).
name: outside
flights:
  # The +35 degree bank held, skidding: the sideslip about +1.1 degrees per 2 of attack.
  - group: skid-right
    ground_velocity: 0
    scenario: s-turn
    start: 8
    duration: 5
    resolution: 346x260
    turn_coordination: 0
    aoa_deg: [2, 4]
    texture: ../ground-photos/road-parking-lawn.jpg
    texture_scale: 0.06
    seed: [201, 202]
  # The -45 degree bank held, skidding: the sideslip of the other sign.
  - group: skid-left
    ground_velocity: 0
    scenario: s-turn
    start: 21
    duration: 5
    resolution: 346x260
    turn_coordination: 0
    aoa_deg: [2, 4]
    texture: ../ground-photos/lawn-meadow.jpg
    texture_scale: 0.06
    seed: [203, 204]
  - group: coordinated-right
    scenario: s-turn
    start: 8
    duration: 5
    resolution: 320x240
    aoa_deg: 3
    sideslip_deg: [0, 2]
    texture: ../ground-photos/farmland.jpg
    texture_scale: 0.17
    seed: 205
  - group: coordinated-left
    scenario: s-turn
    start: 21
    duration: 5
    resolution: 320x240
    aoa_deg: 3
    sideslip_deg: [0, -2]
    texture: ../ground-photos/dirt-road.jpg
    texture_scale: 0.02
    seed: 206
  # Level, a roll into the right bank, its hold and the roll out, half coordinated.
  - group: half-coordinated
    scenario: s-turn
    start: 3
    duration: 12
    resolution: 320x240
    turn_coordination: 0.5
    aoa_deg: 5
    texture: ../ground-photos/farmland.jpg
    texture_scale: 0.17
    seed: 207
  # Both banks and the level part between, skidding.
  - group: s-turn
    ground_velocity: 0
    scenario: s-turn
    start: 9
    duration: 16
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 2
    texture: ../ground-photos/road-parking-lawn.jpg
    texture_scale: 0.06
    seed: 208
  # From 4.8 m down to 2 m.
  - group: landing-2m
    ground_velocity: 0
    scenario: landing
    start: 16.5
    duration: 3
    resolution: 320x240
    aoa_deg: [2, 5]
    sideslip_deg: 1
    texture: ../ground-photos/lawn-meadow.jpg
    texture_scale: 0.06
    seed: [209, 210]
  - group: short-cruise
    scenario: cruise
    duration: 1.5
    resolution: 346x260
    aoa_deg: 4
    sideslip_deg: 2
    texture: ../ground-photos/dirt-road.jpg
    texture_scale: 0.02
    seed: [211, 212]
  - group: short-skid
    ground_velocity: 0
    scenario: s-turn
    start: [10, 23]
    duration: 2
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 3
    texture: ../ground-photos/farmland.jpg
    texture_scale: 0.17
    seed: 213
  - group: short-mission-bank
    scenario: mission
    start: 49
    duration: 1
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 1
    texture: ../ground-photos/road-parking-lawn.jpg
    texture_scale: 0.06
    seed: 214
  - group: vga-distorted
    ground_velocity: 0
    scenario: s-turn
    start: [9, 22]
    duration: 2.5
    resolution: 640x480
    distortion_k1: -0.15
    turn_coordination: 0
    aoa_deg: 2
    texture: ../ground-photos/road-parking-lawn.jpg
    texture_scale: 0.06
    seed: 215
  - group: cruise-sideslip
    scenario: cruise
    duration: 4
    resolution: 320x240
    aoa_deg: 1
    sideslip_deg: [1, 2]
    texture: ../ground-photos/lawn-meadow.jpg
    texture_scale: 0.06
    seed: 216
  # The mission's 30 degree turn, skidding.
  - group: mission-skid
    ground_velocity: 0
    scenario: mission
    start: 43
    duration: 8
    resolution: 320x240
    turn_coordination: 0
    aoa_deg: 4
    texture: ../ground-photos/dirt-road.jpg
    texture_scale: 0.02
    seed: 217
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
