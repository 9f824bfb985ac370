"""How much each cohesive-run choice moves Cd: the choices' runs against
their defaults, paired by seed (data/cohesive_choices.csv; issue 22).

A choice's run and its default share the method, Fr, alpha_c, seed and (for
a choice that keeps the deposit) the deposit sample, so the seed-to-seed
scatter of the sample largely cancels in the paired ratio Cd_choice /
Cd_default. One row per (choice, method, Fr, alpha_c): both means with their
between-seed sd, the mean paired relative change with its standard error,
the cost (mean wall time of each and their ratio; and the ratio of their time
steps, which does not depend on the machine or its load, where the wall
times may come from different machines) and the plugin versions of
both (a pair is only a choice's effect when both ran the same plugin).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["COLUMNS", "choice_table", "largest_changes"]

#: the columns of data/cohesive_choices.csv, in order
COLUMNS = ["choice", "open", "method", "Fr", "alpha_c", "n_seeds", "Cd_default", "Cd_default_sd",
           "Cd_choice", "Cd_choice_sd", "rel_change", "rel_change_sem", "rel_change_min", "rel_change_max",
           "control", "own_change", "own_change_sem",
           "wall_time_default_s", "wall_time_choice_s", "cost_ratio", "steps_ratio", "plugin_default", "plugin_choice", "what"]


def _sd(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1)) if len(x) > 1 else math.nan


def _versions(records) -> str:
    """The plugin versions of some records, as one text ('0.2.0', or '0.1.0 0.2.0' when mixed)."""
    return " ".join(sorted({str(r.get("plugin_version") or "unknown") for r in records}))


def choice_table(records: list[dict], pairs: list[tuple[str, str, str]], choices: list[dict]) -> pd.DataFrame:
    """The choices' effects.

    ``pairs``: (choice name, default run id, choice run id); ``choices``:
    {name, open, what} of each choice; ``records``: the committed records of
    both runs of every pair (a missing one is an error naming it).
    """
    by_id = {r["run"]: r for r in records}
    meta = {c["name"]: c for c in choices}
    run_of = {(name, d_id): c_id for name, d_id, c_id in pairs}       # (choice, its default) -> its run
    groups: dict[tuple, list] = {}
    for name, d_id, c_id in pairs:
        if name not in meta:
            raise ValueError(f"choice {name!r} of run {c_id} is not among the choices {sorted(meta)}")
        d, c = by_id.get(d_id), by_id.get(c_id)
        if d is None or c is None:
            raise ValueError(f"cohesive choices: no record for {d_id if d is None else c_id}")
        for k in ("method", "Fr", "alpha_c", "seed"):
            if d[k] != c[k]:
                raise ValueError(f"{c_id} is paired with {d_id} but their {k} differ ({c[k]} against {d[k]})")
        groups.setdefault((name, d["method"], d["Fr"], d["alpha_c"]), []).append((d, c))
    order = {c["name"]: i for i, c in enumerate(choices)}
    rows = []
    for (name, method, fr, alpha), prs in sorted(groups.items(), key=lambda kv: (order[kv[0][0]],) + kv[0][1:]):
        cd_d = np.array([d["Cd"] for d, _ in prs], dtype=float)
        cd_c = np.array([c["Cd"] for _, c in prs], dtype=float)
        rel = cd_c / cd_d - 1.0
        t_d = float(np.mean([d["wall_time_s"] for d, _ in prs]))
        t_c = float(np.mean([c["wall_time_s"] for _, c in prs]))
        n = len(prs)
        control = meta[name].get("control") or ""
        own = rel
        if control:          # its own effect: against the control that changes only what it needs
            ctl = []
            for d, c in prs:
                ctl_id = run_of.get((control, d["run"]))
                if ctl_id is None or ctl_id not in by_id:
                    raise ValueError(f"choice {name!r}: no run of its control {control!r} paired with {d['run']} "
                                     f"(the control must be measured at every point and seed of the choice)")
                ctl.append(by_id[ctl_id]["Cd"])
            own = cd_c / np.array(ctl, dtype=float) - 1.0
        rows.append({"choice": name, "open": bool(meta[name]["open"]), "method": method, "Fr": float(fr),
                     "alpha_c": float(alpha), "n_seeds": n,
                     "Cd_default": float(cd_d.mean()), "Cd_default_sd": _sd(cd_d),
                     "Cd_choice": float(cd_c.mean()), "Cd_choice_sd": _sd(cd_c),
                     "rel_change": float(rel.mean()),
                     "rel_change_sem": _sd(rel) / math.sqrt(n) if n > 1 else math.nan,
                     "rel_change_min": float(rel.min()), "rel_change_max": float(rel.max()),
                     "control": control, "own_change": float(own.mean()),
                     "own_change_sem": _sd(own) / math.sqrt(n) if n > 1 else math.nan,
                     "wall_time_default_s": t_d, "wall_time_choice_s": t_c, "cost_ratio": t_c / t_d,
                     "steps_ratio": (float(np.mean([c.get("steps") or math.nan for _, c in prs]))
                                     / float(np.mean([d.get("steps") or math.nan for d, _ in prs]))),
                     "plugin_default": _versions(d for d, _ in prs), "plugin_choice": _versions(c for _, c in prs),
                     "what": meta[name]["what"]})
    return pd.DataFrame(rows, columns=COLUMNS)


def largest_changes(table: pd.DataFrame, open_only: bool = True) -> pd.DataFrame:
    """Per (method, Fr, alpha_c): the choice with the largest |own_change| (its
    change against the default, or against its control when it has one; the
    open choices only, by default), that change and its noise, and the seed
    scatter of the default (its between-seed sd over its mean)."""
    t = table[table["open"]] if open_only else table
    rows = []
    for (method, fr, alpha), g in t.groupby(["method", "Fr", "alpha_c"], sort=True):
        i = g["own_change"].abs().idxmax()
        r = g.loc[i]
        rows.append({"method": method, "Fr": fr, "alpha_c": alpha, "choice": r["choice"],
                     "rel_change": r["own_change"], "rel_change_sem": r["own_change_sem"],
                     "seed_scatter_rel": r["Cd_default_sd"] / r["Cd_default"], "n_choices": len(g)})
    return pd.DataFrame(rows)
