$schema: "http://json-schema.org/draft-07/schema#"
description: Sweep configuration of the Cd(Fr, alpha_c) pipeline (SI units)
type: object
properties:
  results: {type: string, description: output folder}
  ranks: {type: integer, minimum: 1, maximum: 1024, description: MPI ranks per run}
  gravity: {type: number, exclusiveMinimum: 0}
  mpi_launcher: {type: string, enum: [mpirun, srun]}
  sweep:
    type: object
    properties:
      Fr:
        type: array
        minItems: 1
        items: {type: number, minimum: 0.05, maximum: 20}
        description: Froude numbers (0.05..20); cannon at and above fr_cannon_min, slow drag below
      Fr_by_method:
        type: object
        additionalProperties: false
        description: 'Froude numbers per method (instead of Fr and fr_cannon_min): a Fr on the boundary of two ranges can be run by both'
        properties:
          slow_drag: {type: array, items: {type: number, minimum: 0.05, maximum: 20}}
          cannon: {type: array, items: {type: number, minimum: 0.05, maximum: 20}}
      alpha_c:
        type: array
        minItems: 1
        items: {type: number, minimum: 0, maximum: 5}
        description: adhesion ratio k3/k1 of the grain-grain contacts
      obstacles:
        type: array
        minItems: 1
        items:
          type: object
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
            screen: {type: string, enum: [r33, r44, r38, r48, c4, wide, tall]}
            shape: {type: string, enum: [flat, disc, wedge, arc]}
            width: {type: number, exclusiveMinimum: 0, maximum: 0.2}
            height: {type: number, exclusiveMinimum: 0, maximum: 0.5}
            apex_deg: {type: number, minimum: 30, maximum: 180}
            curvature: {type: number, minimum: 0, maximum: 1}
          required: [name]
      seeds:
        type: array
        minItems: 1
        items: {type: integer, minimum: 0}
      fr_cannon_min: {type: number, exclusiveMinimum: 0}
      cohesive_parameters:
        oneOf: [{type: boolean}, {type: string, enum: [auto]}]
      cohesive_E_divisor: {type: number, minimum: 1}
    required: [alpha_c, obstacles]
    anyOf: [{required: [Fr]}, {required: [Fr_by_method]}]
  samples: {type: object}
  scene_defaults: {type: object}
  reduction:
    type: object
    properties:
      fit_ranges:
        type: array
        items: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
      postproc:
        type: object
        properties:
          dt_s: {type: number, exclusiveMinimum: 0}
          reference_area: {type: string, enum: [min, max]}
          D_c_rule: {type: string, enum: [stall, drop], description: 'D_c from the basal velocity: obstacle-side end of its stall, or its first drop of drop_frac (postproc.granular.influence_length)'}
          stall_tol: {type: number, minimum: 0, exclusiveMaximum: 1, description: "below drop_frac"}
          drop_frac: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          station_window: {type: string, enum: [transit, force], description: 'snapshots each D_o averages: the force plateau moved earlier by the transit time to the face, or the plateau itself (postproc.run)'}
          width_correction: {type: boolean}
          slow_drag_plateau:
            type: object
            additionalProperties: false
            required: [start_travel_m, end_wall_gap_m]
            description: 'a slow drag''s plateau by the obstacle''s travel (postproc.run.slow_drag_plateau_option); none: found in the force history'
            properties:
              start_travel_m: {type: number, minimum: 0, description: 'travel (m) past the start-up peak and the slow rise'}
              end_wall_gap_m: {type: number, minimum: 0, description: 'the plateau ends when the face is this far (m) from the far wall'}
          flow_values: {type: string, enum: [imposed, measured], description: 'Fr, Cd of the imposed flow (cannon injection, slow-drag speed) or of the flow measured at D_c'}
  atlas: {type: object, description: 'the atlas section (config/atlas.yaml; checked by workflow/schemas/atlas.schema.yaml)'}
required: [sweep]
