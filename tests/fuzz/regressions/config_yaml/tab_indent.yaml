%YAML:1.0
slicer:
	window_ms: 5
