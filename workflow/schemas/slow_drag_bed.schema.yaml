$schema: "https://json-schema.org/draft/2020-12/schema"
description: The slow_drag_bed section of config/slow_drag_bed.yaml (workflow/rules/slow_drag_bed.smk; data/README.md)
type: object
additionalProperties: false
required: [beds, reference_bed]
properties:
  publish:
    type: string
    default: data
    description: folder of the committed products (slow_drag_bed.csv, slow_drag/bed.png, slow_drag/bed/runs/ records)
  atlas_records:
    type: string
    default: data/atlas/runs
    description: "the atlas' run records: the reference bed's runs are the atlas' own (same key), read from here instead of run again"
  reference_bed:
    type: string
    description: the name of the bed that is the atlas' (its runs are the atlas' records); required
  beds:
    type: array
    minItems: 2
    description: the beds, each a deposit of n_grains in the sweep's mould; their depth is what the deposit gives
    items:
      type: object
      additionalProperties: false
      required: [name, n_grains]
      properties:
        name: {type: string, pattern: "^[a-z0-9_]+$", description: "the bed's name (run ids bed_<name>_...)"}
        n_grains: {type: integer, minimum: 1, description: the grains deposited in the mould}
        note: {type: string, description: what the bed is for}
