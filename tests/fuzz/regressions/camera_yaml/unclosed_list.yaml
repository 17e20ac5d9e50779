%YAML:1.0
width: 160
fx: [
