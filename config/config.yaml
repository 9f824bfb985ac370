# Small default sweep (make run): reference cannon, r44, 3 Froude numbers x
# alpha_c in {0, 1}, cohesive-run stiffness (E_n / 10, parameters.yaml
# cohesive_runs) for both so the two curves compare.  About 6 minutes on 2 cores
# (5 min 54 s measured: a deposit and six cannons of 0.45 m of sample).
# Keys and values checked before any job starts (config/README.md):
# workflow/schemas/config.schema.yaml, then the scenes' own (pipeline/param_check.py).
results: results
ranks: 2                      # MPI ranks per LIGGGHTS run (mpirun -np)
gravity: 9.81

sweep:
  Fr: [2.4, 3.6, 4.8]         # V_i = Fr sqrt(g h_i), h_i = 4 cm: 1.5, 2.3, 3.0 m/s
  alpha_c: [0.0, 1.0]
  obstacles:
    - {name: r44, screen: r44}
  seeds: [1]
  fr_cannon_min: 1.6          # below: slow drag
  cohesive_stiffness: auto   # auto: E_n / 10 for every run when any alpha_c > 0

# deposit parameters of the samples, per method (deep-merged over decks/defaults.yaml deposit)
samples:
  cannon:
    sample: {length: 0.30, width: 0.20, thickness: 0.045}
  slow_drag:
    sample: {length: 0.45, width: 0.20, thickness: 0.05}
    trim_walls: []

# overrides of the scene defaults (decks/defaults.yaml), per scene
scene_defaults:
  cannon:
    cannon: {feed_length: 0.45}   # speed vs error: 0.45 m of sample is within 5 % of 0.9 m
    output: {dump_every_s: 0.01}

reduction:
  fit_ranges: [[1.6, 11.2]]   # the study's ranges: [[0.16, 1.6], [1.6, 4.4], [4.8, 7.2], [7.6, 11.2]]
  postproc: {dt_s: 0.025, reference_area: min}
