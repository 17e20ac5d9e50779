# Load shedding's accuracy: flights densified 4x and 10x (each event repeated beside its
# pixel as the run reads it), run with every event and with a cap on the events per slice.
# Seeds 31 and 32: no setting was tuned on them. See docs/performance.md#load-shedding.
name: shedding
min_gt_m: 1
flights:
  - {group: cruise, scenario: cruise, duration: 3, seed: [31, 32], resolution: [320x240, 640x480], densify: [4, 10]}
  - {group: landing, scenario: landing, duration: 3, seed: [31, 32], resolution: [320x240, 640x480], densify: [4, 10]}
  - {group: bank, scenario: mission, start: 49, duration: 3, seed: [31, 32], resolution: [320x240, 640x480],
     densify: [4, 10]}
variants:
  every-event: {}
  shed:
    accumulator: {max_events_per_slice: [50000, 200000]}
