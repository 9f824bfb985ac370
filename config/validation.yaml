# Validation, speed against error, and stability (workflow/rules/validation.smk).
# Its own config, read by the rules file (not merged into the sweep config):
#   snakemake --cores 2 validation          # cannon + reduced full flume vs the reference
#   snakemake --cores 2 speed_vs_error      # fidelity knobs: error against wall time
#   snakemake --cores 2 stability           # hard cases: energy, overlap, lost atoms, guard
#   snakemake --cores 2 full_flume_validation   # the full-size flume (hours)
# Another file: snakemake ... --config validation_config=path.yaml
# Values are the study's (../shared/reference/parameters.yaml) unless marked;
# nothing here is tuned to a target.
# Checked before any job starts: workflow/schemas/validation.schema.yaml, and its
# scene overrides against the scenes' own parameter sets (config/README.md).
results: results                  # tables, plots and validation.md go here
workdir: results/validation       # samples and runs
ranks: 2
reference: ../shared/reference     # numerical_results.yaml, experiments_*.csv
cpu_lock: /tmp/cpu.lock           # every LIGGGHTS run holds it (shared machine); null: no lock
postproc: {dt_s: 0.025, reference_area: min}

# Deposit samples (decks/defaults.yaml deposit, deep-merged); cannon samples
# must be as wide as their flume (the cannon does not stretch them across).
samples:
  w20:  {sample: {length: 0.30, width: 0.20, thickness: 0.045}, seed: 1}
  w10:  {sample: {length: 0.12, width: 0.10, thickness: 0.045}, seed: 1}
  w07:  {sample: {length: 0.12, width: 0.07, thickness: 0.045}, seed: 1}
  R30:  {sample: {length: 0.12, width: 0.10, thickness: 0.045}, seed: 1, grain: {mean_radius: 3.0e-3}}
  R35:  {sample: {length: 0.12, width: 0.10, thickness: 0.045}, seed: 1, grain: {mean_radius: 3.5e-3}}

# 1. Cannon with the validation inputs (parameters.yaml cannon_validation_inputs),
# full 20 cm channel, one run per obstacle.
cannon_validation:
  sample: w20
  overrides:
    flume: {width: 0.20}
    cannon: {V_i: 3.2, h_i: 0.0305, Phi_i: 0.5, D_tir: 0.15, feed_length: 0.80}
    output: {dump_every_s: 0.01}
  obstacles: [r44, tall, wide]

# 1b. Full flume, r44.  "reduced": shorter, lower reservoir (same gate height,
# same flow zone and channel) and a shorter flow; "full": the study's flume.
full_flume:
  postproc: {dt_s: 0.1, reference_area: min}
  D_o_experiments: [0.10, 0.15, 0.20, 0.40, 0.50]   # the experiments' D_o and the study's D_c
  # Fill: a 43 deg reservoir never gets to the scene default 1e-4 J/kg (its surface
  # avalanches toward the gate: 0.04-0.06 J/kg still at t = 0.46 s, 30 cm reservoir),
  # so the fill is stopped at min_time (ke < 0.1 J/kg), then the excess is removed.
  reduced:
    reservoir: {length: 0.30, height_upper: 0.065, height_at_gate: 0.05}
    rest: {ke_per_mass: 0.1, min_time: 0.25}
    flow: {duration: 0.9}
    output: {dump_every_s: 0.02}
  full:
    rest: {ke_per_mass: 0.1, min_time: 0.4}
    output: {dump_every_s: 0.05}  # 140 000 grains: about 20 MB a snapshot
  full_ranks: 2                   # MPI ranks, at most --cores; no CPU lock (a run of hours)
  # variants of the full-size run, each from its fill (snakemake full_flume_sensitivity):
  # departures that test what sets the reservoir's discharge, not tuned values
  sensitivity:
    gate_lift_025: {gate: {opening: lift, lift_speed: 0.25, lift_height: 0.10}}
    # how much the discharge depends on the base and side-wall friction (PVC 19 deg -> 30 deg)
    wall_friction_30: {materials: {pairs: {grain-wall: {friction_deg: 30.0}}}}
    # the reservoir open (no lid): scenes.md gives the reservoir's heights and
    # capacity, not whether it is closed; the default closes it (README)
    open_reservoir: {reservoir: {lid: false}}
    # the study's 22 kg in its 15 L box: a deposit at 30 deg packs 20.7 kg (Phi 0.55);
    # fill_packing.py (reduced box, Phi 0.542 / 0.565 / 0.579 at 30 / 10 / 5 deg, the
    # full box 1.7 % denser) puts Phi 0.587 near 6 deg; the flow's friction stays 30 deg
    fill_22kg: {fill: {friction_deg: 6.0}}
    # the study's summary-table grain-wall k_s, 970 N/m at R_m, not the formula's 526 (reference
    # README): its wall side is nu_w k1_gw = nu_w 2 E_g/(E_g + E_w) E_w R, i.e. nu_w 0.31 -> 0.59862
    wall_ks_table: {materials: {wall: {nu: 0.59862}}}
  # the reduced flume again with other seeds (snakemake flume_scatter): how much each
  # figure moves from run to run, against which a target's miss is judged
  replicas: {seeds: [1, 2, 3]}
  # variants that reach one of the study's inputs by a departure: the validation
  # table lists them after the untuned full-size run (when they have been run)
  departures: [fill_22kg]

# 2. Speed against error: a reduced cannon (reference set V_i 3, h_i 4 cm,
# Phi 0.5, D_tir 15 cm, r44) in a 10 cm channel; each knob varied alone.
# The error of a value is measured against the knob's most faithful value
# ("reference" below: stiffest, smallest step, widest, longest, ...).
speed_vs_error:
  sample: w10
  base:
    flume: {width: 0.10}
    cannon: {V_i: 3.0, h_i: 0.04, Phi_i: 0.5, D_tir: 0.15, feed_length: 0.45, pass_margin: 0.03}
    time_step_fraction: 0.25
    output: {dump_every_s: 0.01, force_every: 10}
  knobs:
    E_n_divided_by:
      key: materials.E_n_divided_by
      values: [1.0, 10.0, 100.0, 1000.0]
      reference: 1.0
    time_step_fraction:
      key: time_step_fraction
      values: [0.05, 0.1, 0.25, 0.5]
      reference: 0.05
    width:
      key: flume.width
      values: [0.20, 0.10, 0.07]
      reference: 0.20
      samples: {0.20: w20, 0.10: w10, 0.07: w07}
    feed_length:
      key: cannon.feed_length
      values: [0.90, 0.45, 0.30]
      reference: 0.90
    D_tir:
      key: cannon.D_tir
      values: [0.25, 0.15, 0.08]
      reference: 0.25
    R_m:
      key: grain.mean_radius
      values: [2.466e-3, 3.0e-3, 3.5e-3]
      reference: 2.466e-3
      samples: {0.002466: w10, 0.003: R30, 0.0035: R35}
    dump_every_s:
      key: output.dump_every_s
      values: [0.002, 0.01, 0.0]
      reference: 0.002
    pass_margin:                  # deletion of passed grains: how far behind the obstacle
      key: cannon.pass_margin
      values: [0.30, 0.10, 0.03]
      reference: 0.30
    feed_exclusion:               # idle feed grains out of the neighbour lists and walls (1 = on, the default; exact)
      key: cannon.feed_exclusion
      values: [false, true]
      reference: false
  tolerances: [0.02, 0.05]
  # F_palier over the same kinematic window for every value (validate_run.physical_plateau):
  # D_tir/V_i + 0.04 s to (feed_length + D_tir)/V_i - 0.01 s; "auto": the detected plateau
  plateau: physical
  postproc: {block_s: 0.01}       # 10 blocks in the 0.1 s window for the standard error

# 3. Stability on hard cases: short reduced cannons (10 cm channel), with an
# energy ledger and overlap/lost-atom checks (validate_run.py --instrument).
stability:
  sample: w10
  base:
    flume: {width: 0.10}
    cannon: {V_i: 3.0, h_i: 0.04, Phi_i: 0.5, D_tir: 0.15, feed_length: 0.20, pass_margin: 0.30,
             tail: 0.0, duration: 0.12}
    output: {dump_every_s: 0.002}
  cases:
    reference:      {overrides: {}}
    impact_7ms:     {overrides: {cannon: {V_i: 7.0, duration: 0.07, feed_length: 0.35}}}
    stiff_kn2p5e6:  {overrides: {materials: {E_n_divided_by: 0.01}, cannon: {duration: 0.08}}}   # k_n = E_n R = 2.5e6 N/m
    alpha1:         {overrides: {materials: {E_n_divided_by: 10.0, pairs: {grain-grain: {alpha_c: 1.0}}}}}
    alpha0p5_en0p5: {overrides: {materials: {E_n_divided_by: 10.0, pairs: {grain-grain: {alpha_c: 0.5, e_n: 0.5}}}}}
    # the same two with the PVC walls kept at the dry stiffness (materials.wall_E_n_divided_by)
    alpha1_dry_walls:         {overrides: {materials: {E_n_divided_by: 10.0, wall_E_n_divided_by: 1.0, pairs: {grain-grain: {alpha_c: 1.0}}}}}
    alpha0p5_en0p5_dry_walls: {overrides: {materials: {E_n_divided_by: 10.0, wall_E_n_divided_by: 1.0, pairs: {grain-grain: {alpha_c: 0.5, e_n: 0.5}}}}}
    dt_at_safe:     {overrides: {time_step_fraction: 0.5}}          # = criticalTimeStepFactor 0.5
    dt_1p05_python: {overrides: {time_step_fraction: 0.525}, expect: python_guard}
    dt_1p05_liggghts: {overrides: {time_step_fraction: 0.5}, timestep_factor: 1.05, expect: liggghts_guard}
    # dump_contacts: true (off unless asked) also dumps a case's contacts at its ledger lines
    # (grain pairs, obstacle, plane walls; about 90 MB per 0.1 s of a 4000-grain cannon) and
    # adds the ledger with the energy stored in them (docs/validation.md, "Energy ledger of
    # cohesive runs"), e.g.  alpha1: {overrides: {...}, dump_contacts: true}
  limits:
    max_overlap_over_R: 0.50      # grain-grain and obstacle; flagged above (the study's soft contacts: 0.1-0.3 R)
    max_wall_overlap_over_R: 1.0  # soft PVC base/side walls: a centre through the wall
    energy_creation_frac: 0.01    # residual (dissipated) below -1 % of the input: energy created
    speed_blowup_factor: 10       # a grain faster than this x sqrt(V_i^2 + 2 g L_box): blow-up
