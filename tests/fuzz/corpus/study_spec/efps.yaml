# The thesis' study of the event time resolution (its section 5.3, figure 5.5): MRE against
# the readout rate, 100 EFPS (10 ms) to 15000 EFPS (66 us), on its mission in daylight. The
# thesis found the MRE always below 18 %, and about 12 % at 15000 EFPS. Shortened to the
# mission's first 20 s at 160x120 with 3 seeds, to run on a 2-core machine in minutes
# (`-j 2`); lengthen `duration`, raise `resolution` or add seeds on a larger machine.
name: efps
flights:
  scenario: mission
  duration: 20
  resolution: 160x120
  efps: [100, 500, 1000, 5000, 15000]
  sensitivity: medium
  lux: 1000
  seed: [1, 2, 3]
variants:
  ours: {}
  thesis-filter:
    altitude_filter: {mode: low-pass}
