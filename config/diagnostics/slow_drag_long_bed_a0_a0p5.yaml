# The same 90 cm bed dry and at alpha_c 0.5 (Fr 0.6, seed 1): see
# slow_drag_long_bed.yaml. About 25 min on 2 cores.
#   python -m snakemake --cores 2 --configfile config/diagnostics/slow_drag_long_bed_a0_a0p5.yaml
results: results/diagnostics/long_bed
ranks: 2
gravity: 9.81
sweep:
  Fr_by_method:
    slow_drag: [0.6]
  alpha_c: [0.0, 0.5]
  obstacles:
    - {name: r44, screen: r44}
  seeds: [1]
  cohesive_parameters: true
samples:
  slow_drag:
    sample: {length: 0.90, width: 0.20, thickness: 0.05}
    trim_walls: []
scene_defaults:
  slow_drag:
    mould: {length: 0.90, width: 0.20}
    drag: {end_gap: 0.05}
    time_step_fraction: 0.45
    output: {dump_every_s: 0.05}
reduction:
  fit_ranges: [[0.32, 1.6]]
  postproc:
    dt_s: 0.025
    reference_area: min
    slow_drag_plateau: {start_travel_m: 0.06, end_wall_gap_m: 0.09}
