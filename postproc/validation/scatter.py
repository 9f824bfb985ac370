"""Run-to-run scatter of the reduced flume (config full_flume.replicas): the
same run with other seeds (the fill lattice's jitter and the grain radii),
each figure's mean, standard deviation and spread over the runs. A target
missed by less than this scatter is not a measured miss.

Rows: quantity, unit, n_runs, one column per run (its seed), mean, sd
(ddof 1), sd_rel (sd / |mean|), spread_rel ((max - min) / |mean|).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from postproc.tables import fmt, markdown_rows

from .sensitivity import flume_measures

__all__ = ["run_label", "scatter_rows", "scatter_markdown"]


def run_label(res: dict, params: dict | None) -> str:
    """A run's column: its seed (params.yaml, else its spec's)."""
    seed = (params or {}).get("seed", ((res.get("spec") or {}).get("overrides") or {}).get("seed"))
    return f"seed {seed}" if seed is not None else str(res.get("run", "?"))


def scatter_rows(runs: list[tuple[str, dict]], rho_kg_m3: float, width_m: float) -> list[dict]:
    """One row per measure of :func:`flume_measures` over the ``(label, result)``
    runs that finished; NaN statistics where fewer than two runs have it."""
    def measures_of(r):
        m = flume_measures(r, rho_kg_m3, width_m)
        m[("basal-velocity maximum (sub-grid)", "m")] = \
            ((r.get("summary") or {}).get("influence") or {}).get("D_peak_subgrid_m")
        return m
    measures = [(lab, measures_of(r)) for lab, r in runs if r.get("status") == "ok"]
    rows = []
    for key in (measures[0][1] if measures else {}):
        q, unit = key
        vals = {lab: m.get(key) for lab, m in measures}
        x = np.array([v for v in vals.values() if v is not None and np.isfinite(v)], dtype=float)
        mean = float(x.mean()) if x.size else float("nan")
        sd = float(x.std(ddof=1)) if x.size >= 2 else float("nan")
        rows.append({"quantity": q, "unit": unit, "n_runs": int(x.size), **vals, "mean": mean, "sd": sd,
                     "sd_rel": sd / abs(mean) if x.size >= 2 and mean else float("nan"),
                     "spread_rel": float(np.ptp(x)) / abs(mean) if x.size >= 2 and mean else float("nan")})
    return rows


def scatter_markdown(df: pd.DataFrame, labels: list[str]) -> str:
    """The section of results/flume_scatter.md; ``labels``: the runs' columns."""
    lines = ["## Reduced flume: run-to-run scatter", "",
             "The reduced flume again with other seeds (the fill lattice's jitter and the grain radii; "
             "`full_flume.replicas`), nothing else changed. sd: standard deviation over the runs "
             "(ddof 1); spread: (max - min) / mean. A target missed by less than this is not a "
             "measured miss.", ""]
    lines += markdown_rows(
        ["quantity", *labels, "mean", "sd", "sd / mean", "spread"],
        [[f"{r.quantity} [{r.unit}]", *(fmt(r.get(lab)) for lab in labels), fmt(r["mean"]), fmt(r["sd"]),
          fmt(r.sd_rel, ".1%"), fmt(r.spread_rel, ".1%")] for _, r in df.iterrows()])
    return "\n".join(lines) + "\n"
