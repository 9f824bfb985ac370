#!/usr/bin/env python3
"""The full flume's flow at the experiments' stations through the whole run
(postproc.history's series, postproc.validation.history's table).

    validate_flume_history.py RESULT.json --reference experiments_flow.csv \
        --csv OUT.csv --md OUT.md --plot OUT.png [--bead B]

RESULT.json is a full-flume result (its folder holds the dumps).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd
import yaml

from postproc.history import flow_history
from postproc.tables import write_rows
from postproc.validation.history import history_markdown, history_rows, station_lags_s
from postproc.validation.plots import plot_history


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result", type=Path)
    ap.add_argument("--reference", type=Path, required=True, help="experiments_flow.csv")
    ap.add_argument("--bead", default="B", help="bead type of experiments_flow.csv [B: 5 mm]")
    ap.add_argument("--csv", type=Path, required=True)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--plot", type=Path, required=True)
    a = ap.parse_args(argv)
    res = json.loads(a.result.read_text())
    summ = res.get("summary") or {}
    if not summ.get("plateau"):
        raise SystemExit(f"{a.result}: no force plateau in the result")
    lab = pd.read_csv(a.reference)
    lab = lab[lab["bead_type"] == a.bead]
    if lab.empty:
        raise SystemExit(f"--bead {a.bead!r}: not in {a.reference.name} "
                         f"(has {sorted(set(pd.read_csv(a.reference)['bead_type']))})")
    stations = sorted(lab["D_o_cm"].astype(float) / 100)
    hist = flow_history(a.result.parent, D_o_m=stations)
    try:
        lags = station_lags_s(summ, stations)
    except ValueError as exc:
        raise SystemExit(str(exc))
    write_rows(a.csv, history_rows(hist))
    params = yaml.safe_load((a.result.parent / "params.yaml").read_text()) or {}
    a.md.parent.mkdir(parents=True, exist_ok=True)
    a.md.write_text(history_markdown(res, params, hist, lags, lab, a.result.parent.name, a.csv.name,
                                     a.plot.name))
    print(f"written {a.md}")
    plot_history(hist, summ["plateau"], lags, lab, a.plot)
    print(f"written {a.plot}")
    return 0


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()
    raise SystemExit(main())
