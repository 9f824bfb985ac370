"""Edits of a rendered cannon deck for the validation's stability runs: the
energy ledger and overlap monitor, gravity on every grain, a scaled time step.

These are text edits of the rendered deck, kept in this one module until the
scene templates take them as options (issue 21: decks split by concern); each
edit raises ValueError when the deck lacks what it edits.
"""
from __future__ import annotations

import math
import re

__all__ = ["LEDGER_COLUMNS", "ledger_lines", "insert_before_last_run", "gravity_on_all", "scale_timestep"]

LEDGER_COLUMNS = "time_s,atoms,ke_J,erot_J,pe_J,w_feed_J,max_overlap_m"


def ledger_lines(params: dict, every: int) -> str:
    """Deck lines of the energy ledger and overlap monitor (cannon decks:
    needs the ``feed`` setforce fix and ``variable t``)."""
    a = math.radians(float(params["flume"]["inclination_deg"]))
    g = float(params["gravity"])
    V = float(params["cannon"]["V_i"])
    return "\n".join([
        "# --- validation ledger (workflow/scripts/validate_run.py) ---",
        "compute vl_erot all erotate/sphere",
        f"variable vl_pe equal -mass(all)*{g:.10g}*({math.sin(a):.12g}*xcm(all,x)-({math.cos(a):.12g})*xcm(all,y))",
        "variable vl_ke equal ke",
        "variable vl_er equal c_vl_erot",
        "variable vl_n equal atoms",
        # the feeding zone's constraint: power -V_i x (X force it cancels)
        f"variable vl_pc equal -{V:.10g}*f_feed[1]",
        "fix vl_wc all ave/time 1 1 1 v_vl_pc ave running",
        "variable vl_w equal f_vl_wc*step*dt",
        "compute vl_pgl all pair/gran/local id delta",
        "compute vl_dmax all reduce max c_vl_pgl[4]",
        "variable vl_d equal c_vl_dmax",
        f'fix vl_print all print {int(every)} "${{t}},${{vl_n}},${{vl_ke}},${{vl_er}},${{vl_pe}},${{vl_w}},${{vl_d}}" '
        f'file ledger.csv screen no title "{LEDGER_COLUMNS}"',
        "",
    ])


def insert_before_last_run(deck: str, lines: str) -> str:
    """``lines`` before the flow run: the cannon's '# flow run' marker (its run
    may be a loop of chunks), else the last 'run N' line."""
    idx = [m.start() for m in re.finditer(r"^# flow run$", deck, re.M)] or \
        [m.start() for m in re.finditer(r"^run \d+", deck, re.M)]
    if not idx:
        raise ValueError("deck: no run command")
    return deck[:idx[-1]] + lines + deck[idx[-1]:]


def gravity_on_all(deck: str) -> str:
    """The energy ledger counts the potential energy of every grain and the
    feeding zone's constraint work; with the feed exclusion, idle grains feel
    no gravity, so the ledger's deck gives it back to all (setforce cancels it
    there, as before the exclusion: the same motion)."""
    return re.sub(r"^fix grav active gravity", "fix grav all gravity", deck, flags=re.M)


def scale_timestep(deck: str, factor: float) -> tuple[str, float, float]:
    """The deck with its ``timestep`` line multiplied by ``factor``."""
    m = re.search(r"^timestep\s+(\S+)", deck, re.M)
    if not m:
        raise ValueError("deck: no timestep line")
    old = float(m.group(1))
    new = old * factor
    return deck[:m.start()] + f"timestep        {new:.10g}" + deck[m.end():], old, new
