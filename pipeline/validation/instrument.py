"""The validation's stability runs' deck instrumentation: options of the
cannon scene (``instrument`` in decks/defaults.yaml, checked by
:func:`decks.scenes.cannon.instrument_plan`, rendered by cannon.j2), set
here for a run; no edit of the rendered text.

- ``energy_ledger_every``: the energy ledger and largest grain-grain overlap
  written to ``ledger.csv`` (columns :data:`LEDGER_COLUMNS`) every that many
  steps, before the flow run;
- ``gravity_on_all``: gravity on every grain (with the feed exclusion the
  idle feed grains feel none; the ledger counts their potential energy, and
  setforce cancels it in the feeding zone: the same motion);
- ``timestep_factor``: the deck's ``timestep`` line multiplied after the
  Python check of the step (the ``liggghts_guard`` runs: the plugin must stop
  LIGGGHTS);
- ``contacts_at_ledger`` (a stability case's ``dump_contacts: true``; absent
  otherwise): the contacts dumped at the ledger lines (grain pairs, the
  obstacle's mesh contacts, the plane walls' forces), for the ledger with the
  energy stored in them (reductions.stored_energy_at_ledger).
"""
from __future__ import annotations

from decks.scenes.cannon import LEDGER_COLUMNS

__all__ = ["LEDGER_COLUMNS", "instrument_options"]


def instrument_options(ledger_every: int | None = None, timestep_factor: float = 1.0,
                       contacts_at_ledger: bool = False) -> dict:
    """The cannon's ``instrument`` overrides of a validation run: the energy
    ledger every ``ledger_every`` steps (None: none) with gravity on every
    grain, the deck's step times ``timestep_factor``, and with
    ``contacts_at_ledger`` (only with a ledger) the contact dumps at its lines."""
    ins = {"energy_ledger_every": None if ledger_every is None else int(ledger_every),
           "gravity_on_all": ledger_every is not None,
           "timestep_factor": float(timestep_factor)}
    if contacts_at_ledger and ledger_every is not None:
        ins["contacts_at_ledger"] = True
    return {"instrument": ins}
