#!/usr/bin/env python3
"""Run-to-run scatter of the reduced flume over seeds (postproc.validation.scatter).

    validate_flume_scatter.py OUT.csv --md OUT.md --runs BASE.json REPLICA.json...
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd
import yaml

from postproc.validation.scatter import run_label, scatter_markdown, scatter_rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--runs", type=Path, nargs="+", required=True)
    a = ap.parse_args(argv)
    runs, p0 = [], None
    for path in a.runs:
        res = json.loads(path.read_text())
        pp = path.parent / "params.yaml"
        params = yaml.safe_load(pp.read_text()) if pp.is_file() else None
        p0 = p0 or params
        runs.append((run_label(res, params), res))
    if p0 is None:
        raise SystemExit("no params.yaml beside any result.json: the grain density and width are unknown")
    df = pd.DataFrame(scatter_rows(runs, float(p0["grain"]["density"]), float(p0["flume"]["width"])))
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    a.md.write_text(scatter_markdown(df, [lab for lab, r in runs if r.get("status") == "ok"]))
    print(df[["quantity", "n_runs", "mean", "sd", "sd_rel"]].to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
