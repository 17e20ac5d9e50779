# The thesis' settings against ours, one change at a time: each variant below puts back one
# of the thesis' choices that evalt changed by measurement (see docs/method.md),
# and `thesis` puts back all of them. Three seeds of the mission's first 20 s at 160x120.
name: ablation
flights:
  scenario: mission
  duration: 20
  resolution: 160x120
  efps: 1000
  seed: [1, 2, 3]
variants:
  ours: {}
  thesis-aggregation:
    altitude: {aggregation: thesis-mean}
  thesis-filter:
    altitude_filter: {mode: low-pass}
  thesis-lk:
    tracker: {window: 50, levels: 5}
  planar-derotation:
    derotation: planar
  fixed-window:
    adaptive_slicing: {enabled: 0}
    slicer: {window_ms: [10, 20]}
  thesis:
    altitude: {aggregation: thesis-mean}
    altitude_filter: {mode: low-pass}
    tracker: {window: 50, levels: 5}
