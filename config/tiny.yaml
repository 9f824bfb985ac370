# A tiny end-to-end sweep for the tests (about a minute on 2 cores): a small
# sample in a 10 cm channel, three Froude numbers, dry grains.
# Merged over config/config.yaml; checked as it is (config/README.md).
results: results_tiny
ranks: 2
sweep:
  Fr: [3.6, 4.8, 6.0]
  alpha_c: [0.0]
  obstacles:
    - {name: r44, screen: r44}
  seeds: [1]
samples:
  cannon:
    sample: {length: 0.12, width: 0.10, thickness: 0.035}
scene_defaults:
  cannon:
    flume: {width: 0.10}
    cannon: {feed_length: 0.25, h_i: 0.03, tail: 0.03}
    output: {dump_every_s: 0.005}
reduction:
  fit_ranges: [[1.6, 11.2]]
  postproc: {dt_s: 0.01, reference_area: min}
