%YAML:1.0
slicer:
  window_msx: 5
