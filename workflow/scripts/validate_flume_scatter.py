#!/usr/bin/env python3
"""Run-to-run scatter of the reduced flume (config full_flume.replicas): the
same run with other seeds (the fill lattice's jitter and the grain radii),
each figure's mean, standard deviation and spread over the runs. A target
missed by less than this scatter is not a measured miss.

    validate_flume_scatter.py OUT.csv --md OUT.md --runs BASE.json REPLICA.json...

Rows: quantity, unit, n_runs, one column per run (its seed), mean, sd
(ddof 1), sd_rel (sd / |mean|), spread_rel ((max - min) / |mean|).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from validate_flume_sensitivity import flume_measures  # noqa: E402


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


def md(df: pd.DataFrame, labels: list[str]) -> str:
    def f(x):
        return "–" if x is None or pd.isna(x) else f"{x:.4g}"

    def pc(x):
        return "–" if pd.isna(x) else f"{x:.1%}"
    lines = ["## Reduced flume: run-to-run scatter", "",
             "The reduced flume again with other seeds (the fill lattice's jitter and the grain radii; "
             "`full_flume.replicas`), nothing else changed. sd: standard deviation over the runs "
             "(ddof 1); spread: (max - min) / mean. A target missed by less than this is not a "
             "measured miss.", "",
             "| quantity | " + " | ".join(labels) + " | mean | sd | sd / mean | spread |",
             "|---|" + "---|" * (len(labels) + 4)]
    for _, r in df.iterrows():
        lines.append(f"| {r.quantity} [{r.unit}] | " + " | ".join(f(r.get(lab)) for lab in labels)
                     + f" | {f(r['mean'])} | {f(r['sd'])} | {pc(r.sd_rel)} | {pc(r.spread_rel)} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--runs", type=Path, nargs="+", required=True)
    a = ap.parse_args(argv)
    runs, labels, p0 = [], [], None
    for path in a.runs:
        res = json.loads(path.read_text())
        pp = path.parent / "params.yaml"
        params = yaml.safe_load(pp.read_text()) if pp.is_file() else None
        p0 = p0 or params
        lab = run_label(res, params)
        runs.append((lab, res))
        labels.append(lab)
    if p0 is None:
        raise SystemExit("no params.yaml beside any result.json: the grain density and width are unknown")
    df = pd.DataFrame(scatter_rows(runs, float(p0["grain"]["density"]), float(p0["flume"]["width"])))
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    ok = [lab for lab, r in runs if r.get("status") == "ok"]
    a.md.write_text(md(df, ok))
    print(df[["quantity", "n_runs", "mean", "sd", "sd_rel"]].to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
