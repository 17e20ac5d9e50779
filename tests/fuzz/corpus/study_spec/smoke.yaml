# A study in a few seconds, for ctest: two seeds of a short mission, the default pipeline
# against the thesis' low-pass output filter.
name: smoke
min_gt_m: 1
flights:
  scenario: mission
  duration: 1.5
  seed: [1, 2]
  resolution: 160x120
  efps: 1000
variants:
  default: {}
  low-pass:
    altitude_filter: {mode: low-pass}
