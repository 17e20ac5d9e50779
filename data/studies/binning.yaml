# What a slow core's operating point costs in accuracy: the flow's images binned 2x2
# (`tracker.binning: 2`, what `auto` shedding does when a core cannot afford FAST and the
# pyramids at the sensor's size), and the few events and corners a quarter of a core affords
# (20 000 events and 30 corners a slice at 640x480), each alone and together. Eleven 3 s
# flights at 640x480: cruise, landing, a bank, a distorted mission; seeds 31-35, tuned on by
# nothing. About 5 minutes with -j 2. See docs/performance.md#load-shedding.
name: binning
min_gt_m: 1
flights:
  - {group: cruise, scenario: cruise, duration: 3, seed: [31, 32, 33], resolution: 640x480}
  - {group: landing, scenario: landing, duration: 3, seed: [31, 32, 33], resolution: 640x480}
  - {group: bank, scenario: mission, start: 49, duration: 3, seed: [31, 32, 33], resolution: 640x480}
  - {group: mission, scenario: mission, duration: 3, seed: [34, 35], resolution: 640x480, distortion_k1: -0.15}
variants:
  every-event: {}
  binned: {tracker: {binning: 2}}
  quarter-core: {accumulator: {max_events_per_slice: 20000}, features: {max_corners: 30}}
  quarter-core-binned: {tracker: {binning: 2}, accumulator: {max_events_per_slice: 20000}, features: {max_corners: 30}}
