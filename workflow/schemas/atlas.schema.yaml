$schema: "https://json-schema.org/draft/2020-12/schema"
description: The atlas section of config/atlas.yaml (workflow/rules/atlas.smk; data/README.md)
type: object
additionalProperties: false
properties:
  publish:
    type: string
    default: data
    description: folder of the committed products (cd_atlas.csv, cd_atlas_fits.csv, plots, atlas/runs/ records)
  fit_ranges:
    type: array
    minItems: 1
    description: 'Fr ranges of the fits Cd = a Fr^-b, each of one method, bounds inclusive'
    items:
      type: object
      additionalProperties: false
      required: [name, method, Fr_lo, Fr_hi]
      properties:
        name: {type: string, description: the range's name in the fits table}
        method: {type: string, enum: [slow_drag, cannon], description: the runs the range takes}
        Fr_lo: {type: number, exclusiveMinimum: 0, description: lower bound}
        Fr_hi: {type: number, exclusiveMinimum: 0, description: upper bound}
  withhold:
    type: array
    default: []
    description: 'runs computed but not published (a setting that failed its check): the look-up refuses that part of the domain; listed in atlas/withheld.csv with the reason'
    items:
      type: object
      additionalProperties: false
      required: [method, alpha_c, reason]
      properties:
        method: {type: string, enum: [slow_drag, cannon], description: the runs' method}
        alpha_c: {type: array, minItems: 1, items: {type: number, minimum: 0}, description: the alpha_c withheld}
        reason: {type: string, description: why (the failed check and its figure)}
  tolerance_rel:
    type: number
    exclusiveMinimum: 0
    maximum: 1
    default: 0.05
    description: a trim keeps the mean Cd within this relative difference of the reference size
  reference_size:
    type: object
    additionalProperties: false
    required: [check]
    description: the trims' check (atlas setting against the reference size)
    properties:
      overrides:
        type: object
        additionalProperties: false
        default: {}
        description: the reference value of every trimmed key, merged over the atlas config
        properties:
          samples: {type: object, description: deposit parameters per method}
          scene_defaults: {type: object, description: scene parameters per scene}
      check:
        type: object
        additionalProperties: false
        required: [Fr_by_method, alpha_c, seeds]
        description: the check points, each also in the atlas sweep
        properties:
          Fr_by_method:
            type: object
            additionalProperties: false
            properties:
              slow_drag: {type: array, items: {type: number}, description: slow-drag Fr checked}
              cannon: {type: array, items: {type: number}, description: cannon Fr checked}
          alpha_c: {type: array, minItems: 1, items: {type: number, minimum: 0}, description: alpha_c checked}
          seeds: {type: array, minItems: 2, items: {type: integer, minimum: 0}, description: seeds (at least 2, for a scatter)}
required: [publish, fit_ranges, reference_size]
