# Defaults of the study's scenes (../shared/reference/parameters.yaml), SI units.
# decks.params.default_params(scene) = deep merge of `common` and `<scene>`.
# Keys marked "derived" are computed at render time and written to params.yaml.

common:
  seed: 20090101
  gravity: 9.81
  grain:
    mean_radius: 2.466e-3     # bead type B
    radius_spread: 0.02       # uniform within +-2 %
    density: 2500.0
  # element parameters: k_n = E_n R, k_s = nu k_n; pair parameters (walton laws)
  materials:
    grain:    {E_n: 1.0e+7,    nu: 0.21}
    wall:     {E_n: 3.5714e+5, nu: 0.31}   # PVC base / side walls, mould walls, gate
    obstacle: {E_n: 1.0e+7,    nu: 0.34}
    pairs:
      grain-grain:    {e_n: 0.5, friction_deg: 30.0, alpha_c: 0.0}
      grain-wall:     {e_n: 0.5, friction_deg: 19.0}   # README: wall 19 deg
      grain-obstacle: {e_n: 0.5, friction_deg: 18.0}   # README: obstacle 18 deg
    E_n_divided_by: 1.0            # 10 for the cohesive runs (parameters.yaml cohesive_runs)
    wall_E_n_divided_by: null      # null: as E_n_divided_by (the study); 1 keeps the PVC walls at the dry stiffness
    critical_time_step_factor: 0.5 # the plugin stops LIGGGHTS above this x dt_crit
    # readings of the cohesive law that the reference leaves open (decision 0029,
    # docs/contact_models.md "Switches the reference leaves open"); the defaults
    # are today's law, kept pending issue 22's measurement; a deck gets a
    # `fix property/global` line only for a value other than the default
    choices:
      # k_s in the adhesive states 3 and 4: k2_over_k1 (k_s k2/k1, as in state 2;
      # decision 0002) or k1 (plain k_s there); state 2 keeps k_s k2/k1 either way
      adhesive_tangential_stiffness: k2_over_k1
      # the normal state: trial_force (f2 = k2 (delta - delta_c) against the k1, 0
      # and -k3 lines; decision 0005) or overlap_rate (the state table read
      # literally, by the sign of the overlap rate; one more contact history value)
      state_classification: trial_force
      # the Coulomb limit: net_normal (tan(phi) (F_n - F_n^adh), zero in state 4)
      # or bonded (tan(phi) max(F_n, 0) + F_s^coh: the cohesion alone holds the
      # spring in state 4, and a higher limit in state 3)
      state4_tangential: net_normal
  time_step_fraction: 0.25         # dt = fraction x dt_crit (about 1e-5 s for the reference grains)
  time_step: null                  # or an explicit step (s), checked against the safe step
  neighbor_skin: 1.0e-3            # m (about 0.2 grain diameter)
  output:
    force_every: 10                # steps between force.csv lines
    dump_every_s: 0.01             # per-grain dumps, s (0: none)
    contacts_every_s: 0.0          # contact dumps, s (0: none)
    thermo_every: 1000             # steps
    restart_every_s: 0.0           # restart files of the flow phase, s (0: none); cannon and full flume

deposit:
  scene: deposit
  # the sample wanted after the wall layer is removed; the mould is derived:
  # mould = sample + 2 (trim - R_max) on every trimmed wall
  # thickness sizes the grain count, N = Phi_expected L W h / V_grain; or n_grains
  # gives N itself (thickness null), the thickness then what the deposit gives
  sample: {length: 0.50, width: 0.20, thickness: 0.045, n_grains: null}
  trim: 0.0074                     # grains whose centre is closer than this to a mould side wall are removed (1.5 d)
  trim_walls: [x_lo, x_hi, z_lo, z_hi]   # [] keeps the wall layer (slow-drag bed)
  fill:
    solid_fraction_expected: 0.60  # sizes the grain count: N = Phi L W h / V_grain
    lattice_gap: 0.10              # initial cubic lattice spacing = 2 R_max (1 + gap)
    initial_speed: 1.0             # m/s downward (the study's help to the deposit)
  rest:
    ke_per_mass: 1.0e-5            # J/kg: stop when the kinetic energy per unit mass is below
    min_time: 0.05                 # s, not checked before
    check_every_s: 0.005           # s
    max_time: 2.0                  # s: error if not at rest by then
  output:
    dump_every_s: 0.0

cannon:
  scene: cannon
  sample: null                     # path to a deposit's sample.data (required)
  flume: {inclination_deg: 43.0, width: 0.20}
  obstacle:
    # as written: shape / width / height (m) run as given; screen (r33 r44 r38 r48
    # c4 wide tall) is a shorthand that fills in those not given (a conflicting
    # value is an error); without a screen, what is not given is r44's (flat 4 x 4 cm)
    screen: null
    shape: null                    # flat | disc | wedge | arc
    width: null
    height: null
    depth: 0.01                    # length of the block behind the face (m)
    elevation: 0.0
    apex_deg: 90.0                 # wedge
    curvature: 0.5                 # arc: (width/2)/R_c in [0, 1]
    n_facets: 8                    # arc
    z_centre: null                 # derived: flume.width / 2
  cannon:
    V_i: 3.0
    h_i: 0.04
    Phi_i: 0.5
    D_tir: 0.15
    feed_length: 1.0               # m of sample fed (tiled from the deposit sample)
    duration: null                 # s; derived: feed_length / V_i + tail
    tail: 0.05                     # s after the last grain leaves the feeding zone
    pass_margin: 0.03              # m behind the obstacle's rear: grains beyond are deleted
    roi_height: 0.25               # m: grains above are deleted
    upstream_margin: 0.02          # m behind the sample's back
    feed_exclusion: true           # feed grains far from x_feed skip neighbour lists, walls, gravity (exact; README)
    feed_exclusion_chunk: 0.005    # m of feed travel per chunk (the active zone's margin grows with it; feed_adhesion false: the feed type's lag)
    # cohesive-run choices the reference leaves open (docs/scenes.md, decision 0030; issue 22):
    # how the contacts start at the launch. "fresh": the deposit sample as read back
    # (no contact history, overlaps removed), all grains at V_i at t = 0; "relaxed":
    # the placed sample first rests for relax_time s with the run's adhesion on (walls,
    # obstacle, no feed zone yet), then every grain gets the velocity (V_i, 0, 0) and the flow
    # starts at t = 0 with those contacts kept (needs feed_exclusion: false: an idle
    # feed grain leaves the neighbour lists, and its contacts' history with it)
    cohesive_start: fresh
    relax_time: 0.25               # s of the relaxed start: below 1e-5 J/kg (the deposit's rest) from 0.23 s at h_i 1.5 and 4 cm (relax.csv)
    # gravity of the relaxed start: "normal" the flume gravity's part normal to the base
    # (g cos a along -y: the sample's weight on the base, no slope to slide down);
    # "flume" the flume's own (the sample slides: base friction 19 deg < 43 deg)
    relax_gravity: normal
    # adhesion between the feed (x < x_feed) and the flow: true, one grain type (the
    # study's reading); false, feed grains are type 4 (grain-grain but alpha_c = 0
    # with type 1) and become type 1 at the first chunk boundary after they leave the zone
    feed_adhesion: true
  output:
    dump_every_s: 0.01
  # deck instrumentation of the validation's stability runs (docs/validation.md, Stability)
  instrument:
    energy_ledger_every: null      # steps between ledger.csv rows (energy ledger, largest overlap); null: none
    gravity_on_all: false          # gravity on the idle feed grains too (cannon.feed_exclusion leaves it off there)
    timestep_factor: 1.0           # the deck's timestep line x this, after the Python check (the plugin's guard)
    # contacts_at_ledger: true (absent: false; needs energy_ledger_every) dumps the contacts at the
    # ledger lines (pairs, obstacle, plane walls' forces) and the feed's power in ledger.csv

slow_drag:
  scene: slow_drag
  sample: null                     # path to a deposit's sample.data (required; deposit with trim_walls [])
  # how the bed's deposit settled (docs/scenes.md, decision 0030; issue 22): "dry" with the
  # deposit's own materials, made cohesive at the drag (the bed shared by every alpha_c);
  # "settled" with the run's adhesion and stiffness (materials.pairs.grain-grain.alpha_c,
  # E_n_divided_by, wall_E_n_divided_by): decks.sweep.expand gives each alpha_c its own
  # bed, and the run refuses a bed whose deposit record (params.yaml) differs
  bed_adhesion: dry
  mould: {length: 0.45, width: 0.20}
  obstacle:
    screen: null                   # as in cannon.obstacle
    shape: null
    width: null
    height: null
    depth: 0.01
    elevation: 0.0
    z_centre: null
  drag:
    speed: 0.5                     # m/s, constant, toward -X (grains flow toward +X in the obstacle frame)
    Fr: null                       # or (speed null) the Froude number of the bed on the path: U = Fr sqrt(g h_e)
    start_gap: 0.05                # m between the far wall (x = L) and the obstacle's rear at t = 0
    end_gap: 0.05                  # m between the obstacle face and the wall x = 0 at the end
  output:
    dump_every_s: 0.02

full_flume:
  scene: full_flume
  flume: {inclination_deg: 43.0, length: 2.0, width: 0.20, wall_height: 0.15, flow_zone_length: 1.0}
  reservoir:
    length: 1.0
    height_upper: 0.10
    height_at_gate: 0.05
    # lid: the reservoir closed by a PVC plate through the tops of its end walls
    # (10 cm at the upper end, 5 cm at the gate: a 15 L box "filled to capacity"),
    # put in after the excess removal and kept during the flow; false = open
    # reservoir (the fill's surface free once the gate opens)
    lid: true
    # which grains the box keeps after the fill: "grain_top" those whose whole
    # volume is under its top (centres r_max below; the lid on the top): the
    # study's 15 L and 5 cm gate; "grain_centre" those whose centre is under it,
    # the lid r_max above (a box 2.5 mm taller, 15.5 L, gate 5.25 cm: the earlier default)
    cut: grain_top
  fill:
    mass_target: 22.0              # kg (information: the fill is the reservoir volume after excess removal)
    fill_factor: 1.8               # lattice column height / reservoir height (lattice Phi ~0.42)
    lattice_gap: 0.05
    initial_speed: 1.0             # m/s toward the base
    # gravity during the fill: "normal" = normal to the base (-y), switched to the
    # flume's 43 deg at the gate opening (README: a departure); "inclined" = 43 deg
    # all along, as the lab, but a 1 m reservoir then slides onto its gate and
    # pours over it (the deck stops with an error when the fill loses grains)
    gravity: normal
    # grain-grain friction (deg) of the deposit only, the pair's restored after the
    # excess removal (a denser fill: the study's 22 kg in 15 L); null = the pair's
    friction_deg: null
    # a fill.data written by an earlier run with the same reservoir: the flow starts
    # from it, the fill is skipped (contact history is not in a data file: it starts
    # from zero at the opening); null = fill here
    from_data: null
  gate:
    # "instant": removed at t = 0 (the study); "lift": moved normal to the base at
    # lift_speed, the opening growing from the base, and removed once lifted by
    # lift_height (a departure, to measure how the discharge depends on the gate)
    opening: instant
    lift_speed: 1.0                # m/s
    lift_height: 0.2               # m
  rest:
    # the fill stops once below 0.1 J/kg after 0.4 s (with "inclined" gravity
    # a 43 deg reservoir never settles further); the excess is then removed
    ke_per_mass: 0.1
    min_time: 0.4
    check_every_s: 0.005
    max_time: 2.0
  obstacle:
    screen: null                   # as in cannon.obstacle
    shape: null
    width: null
    height: null
    depth: 0.01
    elevation: 0.0
    z_centre: null
    end_gap: 0.0                   # m between the obstacle's rear and the flume's lower end
  flow:
    duration: 2.0                  # s after the gate is removed
    roi_height: 0.25
  output:
    dump_every_s: 0.05
    restart_every_s: 0.05          # the long scene: an interrupted run resumes from restart/
