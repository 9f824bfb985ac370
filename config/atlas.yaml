# The Cd(Fr, alpha_c) atlas (make atlas; workflow/rules/atlas.smk; data/README.md).
# The study's sweep on the r44 screen: alpha_c 0, 0.2, 0.5, 1 with the
# cohesive-run stiffness for all (E_n / 10, parameters.yaml cohesive_runs), the
# slow drag over 0.32-1.6 and the cannon over its three ranges, 3 seeds (each
# its own deposit sample). Every finished run is recorded under
# data/atlas/runs/ (commit them); a run whose record has the current key is
# not run again. The trims (shorter slow-drag mould and cannon feed, the time
# step, fewer dumps, the slow drag's run ending at the window's end) are checked
# against the reference size (atlas.reference_size).
# Checked as any sweep config, and its atlas section by workflow/schemas/atlas.schema.yaml
# (config/README.md).
ranks: 2
gravity: 9.81

sweep:
  Fr_by_method:
    slow_drag: [0.32, 0.6, 1.0, 1.6]
    cannon: [1.6, 2.5, 3.4, 4.4, 4.8, 6.0, 7.2, 7.6, 9.4, 11.2]
  alpha_c: [0.0, 0.2, 0.5, 1.0]
  obstacles:
    - {name: r44, screen: r44}
  seeds: [1, 2, 3]
  cohesive_stiffness: true

# deposit samples, per method (over decks/defaults.yaml deposit)
samples:
  cannon:
    sample: {length: 0.30, width: 0.20, thickness: 0.045}
  slow_drag:
    # the reference's bed (scenes.md section 4, parameters.yaml slow_drag): about
    # 25 000 grains in the 45 x 20 cm mould, walls kept; its depth is what the
    # deposit gives (about 3.1 cm: the 4 cm obstacle stands out of it), measured
    # on the obstacle's path and recorded with every run (decision 0032)
    sample: {length: 0.45, width: 0.20, thickness: null, n_grains: 25000}
    trim_walls: []

# the atlas setting of each scene (trims; reference values in atlas.reference_size)
scene_defaults:
  cannon:
    cannon: {feed_length: 0.45}
    time_step_fraction: 0.45
    output: {dump_every_s: 0.02}
    neighbor_skin: 0.002           # m: fewer list builds, no force changed (decision 0037)
  slow_drag:
    mould: {length: 0.45, width: 0.20}
    drag: {end_gap: 0.12}          # the run ends where the plateau does (below)
    time_step_fraction: 0.45
    output: {dump_every_s: 0.05}

reduction:
  postproc:
    dt_s: 0.025
    reference_area: min
    # a slow drag's plateau by travel, one rule for every alpha_c (decision 0032,
    # from the 90 cm beds of config/slow_drag_plateau.yaml): from 20 cm of travel
    # (past the start-up peak and the slow rise of the dry and fast beds) until the
    # face is 12 cm from the far wall (where its steep rise starts, 6-12 cm): 20-27 cm
    slow_drag_plateau: {start_travel_m: 0.20, end_wall_gap_m: 0.12}

atlas:
  publish: data                    # committed products: data/cd_atlas*.{csv,png,svg}, data/atlas/
  fit_ranges:
    - {name: slow_drag, method: slow_drag, Fr_lo: 0.32, Fr_hi: 1.6}
    - {name: cannon_1, method: cannon, Fr_lo: 1.6, Fr_hi: 4.4}
    - {name: cannon_2, method: cannon, Fr_lo: 4.8, Fr_hi: 7.2}
    - {name: cannon_3, method: cannon, Fr_lo: 7.6, Fr_hi: 11.2}
  tolerance_rel: 0.05              # a trim must keep the mean Cd within 5 % of the reference size
  # computed, not published (data/atlas/withheld.csv): none
  withhold: []
  reference_size:
    # the reference value of every trimmed key (merged over this file's samples / scene_defaults);
    # a deposit left untrimmed (the slow drag's bed) is the atlas' own: its check runs on it
    overrides:
      samples:
        cannon: {sample: {length: 0.50}}
      scene_defaults:
        cannon:
          cannon: {feed_length: 1.0}
          time_step_fraction: 0.25
          output: {dump_every_s: 0.01}
          neighbor_skin: 0.001
        slow_drag:
          mould: {length: 0.45}
          drag: {end_gap: 0.05}
          time_step_fraction: 0.25
          output: {dump_every_s: 0.02}
    # where the trims are checked: two Fr per method, dry and cohesive, same seeds
    check:
      Fr_by_method: {slow_drag: [0.6, 1.6], cannon: [2.5, 7.2]}
      alpha_c: [0.0, 1.0]
      seeds: [1, 2, 3]
