%YAML:1.0
features:
  max_corners: 15.5
