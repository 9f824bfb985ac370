"""The validation's runs (docs/validation.md): the workflow's side; their
reductions, comparisons and tables are :mod:`postproc.validation`'s.

Modules
-------
specs        config/validation.yaml -> samples and runs (the rules' and the tables' data)
runner       one validation run: render, run (CPU lock, resumable), reduce -> result
segments     the wall-time ledger of a resumable run (wall_segments.json)
instrument   the stability runs' options of the cannon deck (energy ledger, gravity on all, scaled step)
"""
