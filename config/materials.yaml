# The study's material studies (make materials; workflow/rules/materials.smk;
# data/README.md): around the cannon's reference set (parameters.yaml
# cannon_reference: V_i 3 m/s, h_i 4 cm, Phi_i 0.5, Fr 4.8, the r44 screen), one
# material parameter at a time over the values of parameters.yaml
# parametric_ranges, 3 seeds. The grain scale (R_m) also at Fr 2.5 and 7.2.
# What each parameter changes (the grains, the obstacle, the walls, the deposit):
# decks/material_parameters.py and docs/decisions/0033-material-studies.md.
# The base is the obstacle studies' (config/parametric.yaml): the cohesive-run
# stiffness (E_n / 10) for every alpha_c, the atlas' cannon trims, dumps every
# 0.01 s. Every finished run is recorded under data/materials/runs/ (commit
# them); a run whose record has the current key is not run again.
# Checked as any sweep config, and its materials section by
# workflow/schemas/materials.schema.yaml (config/README.md).
ranks: 2
gravity: 9.81

sweep:
  Fr_by_method:
    cannon: [4.8]                  # replaced by each study's Fr
  alpha_c: [0.0]                   # replaced by each study's alpha_c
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
    output: {dump_every_s: 0.01}
    neighbor_skin: 0.002           # m, as the atlas' cannon (decision 0037)

reduction:
  postproc:
    dt_s: 0.025
    reference_area: min

materials:
  publish: data                    # data/cd_materials.csv, data/materials/ (plots, summary.md, runs/)
  flow_thickness_m: 0.04           # h of h/d and c/(rho g h): the injected thickness h_i
  studies:
    - name: k_n
      parameter: k_n_N_m
      note: "normal stiffness of the grains and the obstacle (the base: E_n/10, k_n = 2466 N/m at R_m; the study's own rounds it to 2500)"
      values: [2500, 25000, 250000, 2500000]
      Fr: [4.8]
      alpha_c: [0.0]
    - name: e_n
      parameter: e_n
      note: "restitution of every grain contact"
      values: [0.1, 0.3, 0.5, 0.7, 0.9]
      Fr: [4.8]
      alpha_c: [0.0, 1.0]
    - name: friction_obstacle
      parameter: friction_obstacle_deg
      note: "grain-obstacle friction angle"
      values: [10, 18, 20, 30, 40]
      Fr: [4.8]
      alpha_c: [0.0, 1.0]
    - name: density
      parameter: density_kg_m3
      note: "grain density (deposit and run)"
      values: [500, 1000, 1500, 2000, 2500]
      Fr: [4.8]
      alpha_c: [0.0]
    - name: R_m
      parameter: R_m_mm
      note: "grains' mean radius, the grain scale (l_o/d and h/d from about 13 to 7)"
      values: [1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
      Fr: [4.8]
      alpha_c: [0.0, 1.0]
    - name: R_m_Fr
      parameter: R_m_mm
      note: "the grain scale at the cannon's Fr 2.5 and 7.2, dry"
      values: [1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
      Fr: [2.5, 7.2]
      alpha_c: [0.0]
