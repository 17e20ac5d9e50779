# The thesis' study of the sensor's sensitivity (its section 5.4, figures 5.8 to 5.11): five
# sensitivities in daylight and in low light (about 50 lux) at 5000 EFPS. The thesis found
# very low and low fail, and at low light high best. Shortened to the mission's first 20 s
# at 160x120 with 2 seeds, to run on a 2-core machine in minutes (`-j 2`).
name: sensitivity
flights:
  scenario: mission
  duration: 20
  resolution: 160x120
  efps: 5000
  lux: [1000, 50]
  sensitivity: [very-low, low, medium, high, very-high]
  seed: [1, 2]
variants:
  ours: {}
