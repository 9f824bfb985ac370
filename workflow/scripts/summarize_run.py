#!/usr/bin/env python3
"""Reduce one run folder (postproc.reduce_run) into summary.json, with the
sweep's labels and the run's provenance, and plot its force history.

    python workflow/scripts/summarize_run.py RUN_DIR OUT_JSON --labels JSON --reduction JSON
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from postproc.dumpio import read_force_series  # noqa: E402
from postproc.forces import moving_average_centered  # noqa: E402
from postproc.plots import plot_force_history  # noqa: E402
from postproc.run import load_params, reduce_run  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--labels", default="{}")
    ap.add_argument("--reduction", default="{}", help="postproc options (JSON)")
    ap.add_argument("--force-plot", type=Path)
    args = ap.parse_args(argv)
    params = load_params(args.run_dir)
    params.setdefault("postproc", {}).update(json.loads(args.reduction))
    summary = reduce_run(args.run_dir, params)
    prov_path = args.run_dir / "provenance.json"
    prov = json.loads(prov_path.read_text()) if prov_path.exists() else {}
    out = {**json.loads(args.labels), **summary, "provenance": prov}
    args.out.write_text(json.dumps(out, indent=1, default=float))
    if args.force_plot:
        f = read_force_series(args.run_dir / "force.csv")
        t, fx = np.asarray(f["time_s"]), np.asarray(f["fx_N"])
        sm = moving_average_centered(t, fx, params["postproc"].get("dt_s", 0.025))
        pl = summary.get("plateau") or {}
        win = (pl.get("t_start_s"), pl.get("t_end_s"))
        plot_force_history(t, fx, sm, args.force_plot, plateau=win if None not in win else None,
                           F_palier_N=summary.get("F_palier_N"), title=args.run_dir.name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
