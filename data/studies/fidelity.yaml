# What the simulator's speed settings cost in what a study measures: the default (an image
# every 0.5 px of image motion, each rendered) against the faster settings (bands of rows;
# Hermite keyframes; coarser image steps), on three stretches of the mission (its start, the
# turn, the landing) at 320x240 and two at 640x480, two seeds each, run by the defaults. None
# of these flights was tuned on. About 6 minutes with -j 2 on an idle 2-core machine.
name: fidelity
flights:
  - {group: default, scenario: mission, start: [0, 44, 80], duration: 10, resolution: 320x240, seed: [31, 32]}
  - {group: bands-16, scenario: mission, start: [0, 44, 80], duration: 10, resolution: 320x240, seed: [31, 32],
     band_stride: 16}
  - {group: step-0.25-key-1, scenario: mission, start: [0, 44, 80], duration: 10, resolution: 320x240,
     seed: [31, 32], step_px: 0.25, keyframe_px: 1}
  - {group: step-1, scenario: mission, start: [0, 44, 80], duration: 10, resolution: 320x240, seed: [31, 32],
     step_px: 1}
  - {group: step-1-key-2, scenario: mission, start: [0, 44, 80], duration: 10, resolution: 320x240,
     seed: [31, 32], step_px: 1, keyframe_px: 2}
  - {group: step-1-key-4, scenario: mission, start: [0, 44, 80], duration: 10, resolution: 320x240,
     seed: [31, 32], step_px: 1, keyframe_px: 4}
  - {group: vga-default, scenario: mission, start: [0, 80], duration: 4, resolution: 640x480, seed: [31, 32]}
  - {group: vga-step-1-key-2, scenario: mission, start: [0, 80], duration: 4, resolution: 640x480,
     seed: [31, 32], step_px: 1, keyframe_px: 2}
  - {group: vga-step-1-key-4, scenario: mission, start: [0, 80], duration: 4, resolution: 640x480,
     seed: [31, 32], step_px: 1, keyframe_px: 4}
variants:
  ours: {}
