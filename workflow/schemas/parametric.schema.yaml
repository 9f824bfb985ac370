$schema: "https://json-schema.org/draft/2020-12/schema"
description: The parametric section of config/parametric.yaml (workflow/rules/parametric.smk; data/README.md)
type: object
additionalProperties: false
required: [studies]
properties:
  publish:
    type: string
    default: data
    description: folder of the committed products (cd_obstacles.csv, obstacles/ plots and summary, obstacles/runs/ records)
  reference:
    type: string
    default: ../shared/reference
    description: "the reference digest's folder (experiments_force.csv: the screens' lab Cd); absent: no comparison"
  flow_thickness_m:
    type: number
    exclusiveMinimum: 0
    default: 0.04
    description: 'h_e (m) of the ratio h_o / h_e: the injected flow thickness (cannon.h_i of the reference set)'
  across_Fr:
    type: object
    additionalProperties: false
    required: [Fr, alpha_c, obstacles]
    description: "the shape ratios across Fr: these obstacles (names of the studies', r44 included) also at these cannon Fr and alpha_c, same seeds; cd --obstacle interpolates the ratio in ln Fr within the measured Fr and refuses outside (postproc.atlas.obstacles)"
    properties:
      Fr:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
        description: the cannon Fr besides the studies' own (sweep.Fr_by_method.cannon)
      alpha_c:
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
        description: the adhesion ratios of these runs
      obstacles:
        type: array
        minItems: 1
        items: {type: string}
        description: obstacle names of the studies (their parameters are the studies')
  studies:
    type: array
    minItems: 1
    description: 'the studies, one obstacle parameter each; an obstacle in several studies (same name, same parameters) is one set of runs'
    items:
      type: object
      additionalProperties: false
      required: [name, parameter, obstacles]
      properties:
        name: {type: string, pattern: "^[a-z0-9_]+$", description: "the study's name (a column of cd_obstacles.csv, a plot's name)"}
        parameter:
          type: string
          enum: [screen, obstacle_width_m, h_o_over_h_e, apex_deg, curvature]
          description: the obstacle parameter the study varies (the x axis of its plot)
        note: {type: string, description: what the study is, for the summary}
        obstacles:
          type: array
          minItems: 1
          description: 'the study''s obstacles, as sweep.obstacles entries (name, screen or shape / width / height / apex_deg / curvature, friction_deg)'
          items: {type: object, required: [name]}
