# The cannon's neighbour skin as a speed lever (issue 30, the atlas in an hour; the atlas took it: decision 0037): the
# atlas' cannon setting (config/atlas.yaml) with a neighbour skin of 2 mm instead of
# 1 mm (about 0.4 grain diameter instead of 0.2: fewer neighbour-list builds, more
# pairs in each), at the trim-check points (Fr 2.5 and 7.2, alpha_c 0 and 1, seeds
# 1-3: the atlas' deposits); compare its cd_table.csv and the runs' wall times, run by
# run, with the atlas' records of the same ids (data/atlas/runs/atlas_cannon_*.json).
# The skin changes no force, only when the lists are rebuilt. About 10 min on 2 cores.
#   python -m snakemake --cores 2 --configfile config/diagnostics/cannon_skin.yaml
results: results/diagnostics/cannon_skin
ranks: 2
gravity: 9.81
sweep:
  Fr_by_method:
    cannon: [2.5, 7.2]
  alpha_c: [0.0, 1.0]
  obstacles:
    - {name: r44, screen: r44}
  seeds: [1, 2, 3]
  cohesive_stiffness: true
samples:
  cannon:
    sample: {length: 0.30, width: 0.20, thickness: 0.045}
scene_defaults:
  cannon:
    cannon: {feed_length: 0.45}
    time_step_fraction: 0.45
    output: {dump_every_s: 0.02}
    neighbor_skin: 0.002
reduction:
  fit_ranges: [[1.6, 11.2]]
  postproc:
    dt_s: 0.025
    reference_area: min
