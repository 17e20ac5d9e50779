min_gt_m: '0.3'
flights:
  duration: "0.3"
  seed: [1, '2']
  lux: !!float 5
