"""The comparison of this project's runs with the reference study and the
laboratory (docs/validation.md); the command lines are workflow/scripts/validate_*.py.

The runs themselves (their specs, runner, ledger and deck instrumentation) are
the workflow's: :mod:`pipeline.validation`.

Modules
-------
variants     how a parameter set differs from another (dotted keys, the keys a variant changes)
reductions   what a validation run's folder gives beyond reduce_run: stability checks,
             the cannon's kinematic plateau, the reservoir's discharge, loop statistics
table        the validation table against the study and the lab
sensitivity  the full-size flume's variants against their base
scatter      the reduced flume's run-to-run scatter over seeds
speed        speed against error of the fidelity knobs
stability    the hard cases' table and verdicts
history      the full flume's flow at the experiments' stations through the run
plots        the figures of the above
report       results/validation.md from the sections that exist

The small pure comparisons (rel_diff, compare_row, energy_ledger, ...) are
postproc.validation.checks's.
"""
