flights: {seed: 1}
variants:
  sw: {slicer: {window_ms: [10, 25]}, tracker: {levels: [2, 3]}}
