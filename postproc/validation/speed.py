"""Speed against error of the fidelity knobs (config speed_vs_error).

For each knob and value: F_palier, Cd (imposed flow), wall time, steps, and
the relative error against the knob's reference value (the most faithful
one), the noise of that difference (both runs' SEM), then the cheapest value
within each tolerance (postproc.validation.checks.knob_errors, cheapest_within).
"""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from postproc.validation.checks import cheapest_within, knob_errors
from postproc.tables import fmt, markdown_rows

__all__ = ["collect", "resolved", "speed_table", "speed_markdown"]


def collect(runs: dict, runs_dir: Path) -> list[dict]:
    """One row per speed-against-error run of ``runs`` (the validation's runs as
    expanded by :func:`pipeline.validation.specs.expand`), from its result.json."""
    rows = []
    for rid, r in sorted(runs.items()):
        if r["group"] != "sve":
            continue
        src = r.get("same_as", rid)
        path = runs_dir / src / "result.json"
        res = json.loads(path.read_text()) if path.exists() else {}
        s = res.get("summary") or {}
        imp = s.get("imposed") or {}
        rows.append({"knob": r["knob"], "key": r["key"], "value": r["value"],
                     "is_reference": r["is_reference"], "run": src, "status": res.get("status", "missing"),
                     "F_palier_N": s.get("F_palier_N"), "F_palier_sem_N": s.get("F_palier_sem_N"),
                     "Cd": imp.get("Cd"), "Fr": imp.get("Fr"),
                     "plateau_s": (s.get("plateau") or {}).get("duration_s"),
                     "wall_time_s": res.get("wall_time_s"), "steps": res.get("steps"),
                     "time_step_s": res.get("time_step_s"),
                     "through_walls": (res.get("leaks") or {}).get("count")})
    return rows


def resolved(r) -> str:
    e, n = r.get("rel_error"), r.get("noise_rel")
    if e is None or n is None or pd.isna(e) or pd.isna(n) or r.get("is_reference"):
        return "–"
    if n == 0:
        return "exact" if abs(e) < 1e-12 else "yes"
    return "yes" if abs(e) > 2 * n else "no"


def speed_table(rows: list[dict]) -> tuple[pd.DataFrame, list[dict]]:
    """(every run's row, with its errors where its knob's reference ran; the
    rows with errors) of :func:`collect`'s rows."""
    ok = [r for r in rows if r["status"] == "ok"]
    have_ref = {r["knob"] for r in ok if r["is_reference"]}
    rows_e = knob_errors([r for r in ok if r["knob"] in have_ref])
    df = pd.DataFrame(rows_e + [r for r in rows if r["status"] != "ok" or r["knob"] not in have_ref])
    return df, rows_e


def _base_value(base: dict, key: str):
    """The base set's value of the dotted ``key``, or "(scene default)"."""
    cur = base
    for part in key.split("."):
        cur = cur.get(part, {}) if isinstance(cur, dict) else {}
    return cur if not isinstance(cur, dict) else "(scene default)"


def speed_markdown(df: pd.DataFrame, rows: list[dict], rows_e: list[dict], sv: dict, plot: bool) -> str:
    """The section of results/speed_vs_error.md; ``sv``: the config's speed_vs_error."""
    tols = sv.get("tolerances", [0.02, 0.05])
    L = ["## Speed against error", "",
         "Reduced cannon (10 cm channel, V_i 3 m/s, h_i 4 cm, Phi_i 0.5, D_tir 15 cm, r44); each knob "
         "varied alone around the base set; error = F_palier relative to the knob's most faithful value "
         "(marked ref). 'noise' = the two runs' combined standard error of F_palier: an error below it "
         "is not resolved.", ""]
    L += markdown_rows(
        ["knob", "value", "F_palier (N)", "Cd", "error", "noise", "resolved (> 2 noise)", "wall time (s)",
         "cost vs ref", "steps", "grains through walls"],
        [[r.knob, f"{r.value:g}{' (ref)' if r.is_reference else ''}",
          # a missing force shows as nan (a run that failed), not as the dash
          r.F_palier_N if pd.isna(r.F_palier_N) else f"{r.F_palier_N:.3f}",
          fmt(r.Cd, ".3f"), fmt(r.get("rel_error"), "+.1%"), fmt(r.get("noise_rel"), ".1%"), resolved(r),
          fmt(r.wall_time_s, ".1f"), fmt(r.get("cost_rel"), ".2f"), r.steps,
          fmt(r.get("through_walls"), ".0f")]
         for _, r in df.sort_values(["knob", "value"]).iterrows()])
    L += ["", "Cheapest value of each knob within the tolerance (the others at the base), among the "
          "runs where no grain went through a wall:", ""]
    clean = [r for r in rows_e if not r.get("through_walls")]
    best = {t: cheapest_within(clean, t) for t in tols}
    cheapest = []
    for k in sorted({r["knob"] for r in rows_e}):
        cells = []
        for t in tols:
            b = best[t].get(k)
            cells.append("–" if b is None else f"{b['value']:g} ({b['wall_time_s']:.0f} s, {b['rel_error']:+.1%})")
        cheapest.append([k, _base_value(sv["base"], sv["knobs"][k]["key"]), *cells])
    L += markdown_rows(["knob", "base value", *(f"within {t:.0%}" for t in tols)], cheapest)
    L += ["", "Wall times are single runs on a shared 2-core machine (repeat runs of the same set "
          "differ by about 15 %); F_palier's standard error on this short (0.1 s) plateau is 3-5 % per "
          "run, so errors below about 2 x noise are not resolved and 'within 2 %' is a statement about "
          "the measured means only. D_tir is part of the scene's definition (the flow accelerates "
          "under gravity over D_tir before the obstacle), so its error is a change of the "
          "experiment rather than a numerical error."]
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        L += ["", "Runs missing or failed: " + ", ".join(f"{r['run']} ({r['status']})" for r in bad)]
    if plot:
        L += ["", "![speed vs error](plots/speed_vs_error.png)"]
    return "\n".join(L) + "\n"
