$schema: "https://json-schema.org/draft/2020-12/schema"
description: The materials section of config/materials.yaml (workflow/rules/materials.smk; pipeline/material_sweep.py; data/README.md)
type: object
additionalProperties: false
required: [studies]
properties:
  publish:
    type: string
    default: data
    description: folder of the committed products (cd_materials.csv, materials/ plots and summary, materials/runs/ records)
  flow_thickness_m:
    type: number
    exclusiveMinimum: 0
    default: 0.04
    description: 'h (m) of the table''s h/d and of c/(rho g h): the injected flow thickness (cannon.h_i of the reference set)'
  studies:
    type: array
    minItems: 1
    description: 'the studies, one material parameter each, around the base sweep (its obstacle, seeds and settings); a value equal to the base''s own is the base run (mat_reference_*)'
    items:
      type: object
      additionalProperties: false
      required: [name, parameter, values, Fr, alpha_c]
      properties:
        name: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "the study's name (a column of cd_materials.csv, a plot's name, part of its run ids); not 'reference'"}
        parameter:
          type: string
          enum: [k_n_N_m, e_n, friction_obstacle_deg, density_kg_m3, R_m_mm]
          description: 'the material parameter the study varies (decks.material_parameters.PARAMETERS: what each changes, its unit and range)'
        note: {type: string, description: what the study is, for the summary}
        values:
          type: array
          minItems: 1
          items: {type: number}
          description: the parameter's values, in its unit (each once; its range is checked by pipeline.material_sweep)
        Fr:
          type: array
          minItems: 1
          items: {type: number, exclusiveMinimum: 0}
          description: the cannon Fr of the study's runs
        alpha_c:
          type: array
          minItems: 1
          items: {type: number, minimum: 0}
          description: the adhesion ratios of the study's runs
