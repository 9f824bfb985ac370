$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  The validation runs' config (config/validation.yaml, or --config
  validation_config=FILE): workflow/rules/validation.smk,
  pipeline/validation/specs.py. Snakemake fills in every `default` (the
  value the code uses when the key is absent); keys without one are required
  or mean something by their absence (their description says what). The scene
  overrides (samples, overrides, base, reduced, full, sensitivity) are checked
  against the scenes' parameter sets by pipeline/param_check.py.
type: object
additionalProperties: false
properties:
  results:
    type: string
    default: results
    description: folder of the tables, plots and validation.md
  workdir:
    type: string
    description: 'folder of the samples and runs; no default filled in: absent, <results>/validation'
  ranks:
    type: integer
    minimum: 1
    maximum: 1024
    default: 2
    description: MPI ranks of each run (but the full-size flume's, full_flume.full_ranks)
  reference:
    type: string
    default: ../shared/reference
    description: the reference study's folder (numerical_results.yaml, experiments_*.csv)
  cpu_lock:
    type: [string, "null"]
    default: null
    description: 'a file every LIGGGHTS run holds (flock) while it runs, on a shared machine; null or empty: no lock'
  postproc:
    $ref: config.schema.yaml#/$defs/postproc
    default: {}
    description: the reduction's options of every validation run (below full_flume.postproc and speed_vs_error.postproc)
  samples:
    type: object
    default: {}
    description: 'deposit samples by name, each its deposit parameters over decks/defaults.yaml deposit (seed included)'
    additionalProperties: {type: object, description: a deposit's parameters (checked against the deposit scene)}
  cannon_validation:
    type: object
    additionalProperties: false
    required: [sample, obstacles]
    description: 'the cannon with the validation inputs, one run per obstacle (group cannon); absent: none'
    properties:
      sample: {type: string, description: 'the sample (a name of samples); required'}
      overrides: {type: object, default: {}, description: the cannon scene's parameters (decks/defaults.yaml cannon)}
      obstacles:
        type: array
        minItems: 1
        items: {type: string, enum: [r33, r44, r38, r48, c4, wide, tall]}
        description: 'the screens, one run each; required'
  full_flume:
    type: object
    additionalProperties: false
    description: 'the full flume, reduced and full size, its variants and replicas; absent: none'
    properties:
      postproc:
        $ref: config.schema.yaml#/$defs/postproc
        default: {}
        description: the flume runs' reduction options (over the top-level postproc)
      D_o_experiments:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: []
        description: "the experiments' stations D_o (m) and the study's D_c"
      reduced: {type: [object, "null"], description: 'the reduced flume (flume_reduced): its full_flume parameters; absent: not run'}
      full: {type: [object, "null"], description: 'the full-size flume (flume_full): its full_flume parameters; absent: not run'}
      full_ranks:
        type: integer
        minimum: 1
        default: 2
        description: MPI ranks of the full-size runs (at most --cores; no CPU lock)
      sensitivity:
        type: object
        default: {}
        description: "variants of the full-size run by name, each its parameters over full's (from full's fill unless it changes the fill)"
        additionalProperties: {type: [object, "null"]}
      replicas:
        type: object
        additionalProperties: false
        default: {}
        description: the reduced flume again with other seeds (run-to-run scatter; needs reduced)
        properties:
          seeds:
            type: array
            items: {type: integer, minimum: 0}
            default: []
            description: the replicas' seeds
      departures:
        type: array
        items: {type: string}
        default: []
        description: names of sensitivity variants that reach one of the study's inputs by a departure (listed in the validation table)
  speed_vs_error:
    type: object
    additionalProperties: false
    required: [sample, knobs]
    description: 'speed against error: a reduced cannon, each knob varied alone; absent: none'
    properties:
      sample: {type: string, description: 'the default sample (a name of samples); required'}
      base: {type: object, default: {}, description: the cannon scene's parameters every knob is varied around}
      knobs:
        type: object
        minProperties: 1
        description: 'the knobs by name; required'
        additionalProperties:
          type: object
          additionalProperties: false
          required: [key, values, reference]
          properties:
            key: {type: string, description: 'the dotted cannon parameter the knob sets (e.g. cannon.feed_length); required'}
            values: {type: array, minItems: 1, description: 'its values, one run each; required'}
            reference: {description: "the knob's most faithful value (the errors are measured against it); required"}
            samples:
              type: object
              default: {}
              additionalProperties: {type: string}
              description: "a value's own sample (value -> a name of samples); others use speed_vs_error.sample"
      tolerances:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
        default: [0.02, 0.05]
        description: relative errors the table marks each knob's fastest value within
      plateau:
        type: string
        enum: [physical, auto]
        default: auto
        description: 'F_palier over the same kinematic window for every value (physical), or the detected plateau (auto)'
      postproc:
        $ref: config.schema.yaml#/$defs/postproc
        default: {}
        description: these runs' reduction options (over the top-level postproc)
  stability:
    type: object
    additionalProperties: false
    required: [sample, cases]
    description: 'hard cases: short reduced cannons with an energy ledger and overlap/lost-atom checks; absent: none'
    properties:
      sample: {type: string, description: 'the sample (a name of samples); required'}
      base: {type: object, default: {}, description: the cannon scene's parameters of every case}
      cases:
        type: object
        minProperties: 1
        description: 'the cases by name; required'
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            overrides: {type: object, default: {}, description: the case's cannon parameters over base}
            expect:
              type: string
              enum: [ok, python_guard, liggghts_guard]
              default: ok
              description: 'ok; python_guard: the Python check must refuse the step; liggghts_guard: the plugin must stop LIGGGHTS'
            timestep_factor:
              type: number
              exclusiveMinimum: 0
              default: 1.0
              description: "the deck's step multiplied by this after the Python check (liggghts_guard)"
            dump_contacts:
              type: boolean
              description: "true: the contacts dumped at the ledger lines (pairs, obstacle, plane walls), for the ledger with the energy stored in them (stability.md); absent or false: none"
      limits:
        type: object
        additionalProperties: false
        default: {}
        description: what the stability table flags (workflow/scripts/validate_stability.py)
        properties:
          max_overlap_over_R: {type: number, exclusiveMinimum: 0, default: 0.5, description: grain-grain and obstacle overlap / R flagged above}
          max_wall_overlap_over_R: {type: number, exclusiveMinimum: 0, default: 1.0, description: soft-wall overlap / R flagged above}
          energy_creation_frac: {type: number, minimum: 0, default: 0.01, description: 'a residual below minus this fraction of the input: energy created'}
          speed_blowup_factor: {type: number, exclusiveMinimum: 0, default: 10.0, description: 'a grain faster than this x sqrt(V_i^2 + 2 g L_box): blow-up'}
